//! The monitor (`docs/design.md` §6): at every plant step it checks what
//! matters against the *true* robot and person — the person and the curtains
//! that see them, the distance between the robot's capsules and the person's
//! body while the robot moves (not at rest with `|q̇| ≤ stationary_speed`),
//! contacts, the joint and speed limits — and counts the time braked and
//! latched, the equivalent disturbance against `τ_ME`, and (with a trace)
//! one sample per drive sample.

use reachguard::robot::{Data, RobotModel, forward_kinematics};
use reachguard::sim::{ClosedLoop, StepPoint};

use super::report::{SampleRecord, TrajectoryReport};
use super::trajectory::Inputs;
use crate::curtain::Curtain;
use crate::geometry::{capsule_distance, min_along};
use crate::person::body;
use crate::planner::at_rest;
use reachguard::robot::Capsule;

/// What the monitor keeps between steps.
pub(super) struct Monitor {
    /// The first curtain's normal (the person walks along it).
    normal: [f64; 3],
    /// Scratch of the forward kinematics of the true robot.
    fk_data: Data<f64>,
    /// The robot touched the person at the last step, while moving.
    in_contact: bool,
}

impl Monitor {
    /// A monitor of `model`'s robot and a person walking along `normal`.
    pub(super) fn new(model: &RobotModel, normal: [f64; 3]) -> Self {
        Monitor {
            normal,
            fk_data: Data::new(model),
            in_contact: false,
        }
    }

    /// After one plant step of the closed loop `lp` (ending at `point.t`):
    /// the time braked, the equivalent disturbance's share of `τ_ME`, the
    /// [`Monitor::observe`]ation, the time latched and the trace.
    pub(super) fn after_step(
        &mut self,
        inputs: Inputs<'_>,
        lp: &ClosedLoop,
        curtains: &mut [Curtain],
        point: &StepPoint,
        report: &mut TrajectoryReport,
    ) {
        if lp.braked() {
            report.braked_s += point.h;
        }
        if let Some(eq) = &point.equivalent_disturbance {
            let bounds = &inputs.setup.model.controller.model_error;
            for (e, bound) in eq.iter().zip(bounds) {
                report.max_model_error_share = report.max_model_error_share.max(e.abs() / bound);
            }
        }
        let (dmin, depth) = self.observe(inputs, lp, curtains, point.t, report);
        if curtains.iter().any(Curtain::latched) {
            report.latched_s += point.h;
        }
        if inputs.setup.trace && point.closes_cycle {
            let q_des = lp.drive().desired_state(point.t).q;
            report.sample_trace.push(SampleRecord {
                t: point.t,
                q: lp.plant().q.clone(),
                q_des,
                distance: dmin,
                person_depth: depth,
            });
        }
    }

    /// The monitor at time `t`: the person and the curtains, the true
    /// robot–person distance and contacts while moving, the limits. Returns
    /// the distance and the person's nearest depth along the curtain normal.
    pub(super) fn observe(
        &mut self,
        inputs: Inputs<'_>,
        lp: &ClosedLoop,
        curtains: &mut [Curtain],
        t: f64,
        report: &mut TrajectoryReport,
    ) -> (f64, f64) {
        let model = &inputs.setup.model;
        let script = &inputs.spec.script;
        let person = body(&script.pose(t), script.lateral, self.normal);
        for c in curtains.iter_mut() {
            c.observe(t, &person);
        }
        let plant = lp.plant();
        let frames = forward_kinematics(model, &mut self.fk_data, &plant.q);
        let mut dmin = f64::INFINITY;
        for (k, link) in model.links.iter().enumerate() {
            for cap in &link.collision {
                let robot = Capsule {
                    a: frames[k].apply(cap.a),
                    b: frames[k].apply(cap.b),
                    radius: cap.radius,
                };
                for part in &person {
                    dmin = dmin.min(capsule_distance(&robot, part));
                }
            }
        }
        let moving = !(at_rest(&lp.drive().desired_state(t))
            && plant
                .qd
                .iter()
                .all(|v| v.abs() <= inputs.setup.stationary_speed));
        if moving {
            report.min_clearance_moving = report.min_clearance_moving.min(dmin);
            if dmin < 0.0 && !self.in_contact {
                report.contacts_moving += 1;
            }
            self.in_contact = dmin < 0.0;
        } else {
            self.in_contact = false;
        }
        for (j, l) in model.links.iter().enumerate() {
            if plant.q[j] < l.limits.q_min || plant.q[j] > l.limits.q_max {
                report.joint_limit_violations += 1;
            }
            if plant.qd[j].abs() > l.limits.qd_max {
                report.velocity_limit_violations += 1;
            }
        }
        let depth = person
            .iter()
            .map(|c| min_along(c, self.normal))
            .fold(f64::INFINITY, f64::min);
        (dmin, depth)
    }
}
