//! Recursive Newton–Euler: joint torques from `q, q̇, q̈`, over any scalar.
//!
//! Paper eq. 1: `τ = H(q) q̈ + C(q, q̇) q̇ + F(q̇) + g(q)`. The forward pass
//! propagates angular velocity/acceleration and the linear acceleration of each
//! frame origin in link coordinates (base acceleration `−g⃗` accounts for
//! gravity); the backward pass sums link forces and moments about each joint.
//! Rotor inertia adds `Jm G² q̈_i`; friction (when the model enables it) adds
//! `B G² q̇_i + G·Tc(sign(G q̇_i))` on each joint. O(n) per call, no allocation.

use super::data::Data;
use super::kinematics::{joint_angle, joint_axis_component, rot_apply, rot_t_apply, rx_t};
use super::model::RobotModel;
use super::spatial::{V3, add, cross, cross_cst, cst3, mat_vec_cst, scale_cst, sub, zero3};
use crate::scalar::Scalar;

/// Which terms of eq. 1 an RNEA pass includes (the inertial and velocity terms
/// are given by the `q̇`, `q̈` passed in).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Terms {
    /// Gravity `g(q)`.
    pub gravity: bool,
    /// Friction `F(q̇)` (only when the model enables friction).
    pub friction: bool,
}

impl Terms {
    /// Everything: the torque the motors must deliver.
    pub const ALL: Terms = Terms {
        gravity: true,
        friction: true,
    };
    /// Neither gravity nor friction: `H q̈ + C q̇`.
    pub const INERTIAL: Terms = Terms {
        gravity: false,
        friction: false,
    };
}

/// The friction torque on one joint (joint side) at speed `qd`.
#[inline]
pub(crate) fn friction_torque<S: Scalar>(motor: &super::model::Motor, qd: S) -> S {
    let g = motor.gear_ratio;
    let viscous = S::cst(motor.viscous * g * g) * qd;
    // Motor speed G·q̇ > 0 ⇒ Tc+, < 0 ⇒ Tc−; joint torque G·Tc.
    let (when_pos, when_neg) = if g > 0.0 {
        (g * motor.coulomb[0], g * motor.coulomb[1])
    } else {
        (g * motor.coulomb[1], g * motor.coulomb[0])
    };
    viscous + S::sign_select(qd, when_pos, when_neg)
}

/// `p*` of a link as scalars, and as exact constants when they are.
#[inline(always)]
fn cross_pstar<S: Scalar>(dh: &super::model::Dh, a: V3<S>) -> V3<S> {
    match dh.pstar_point {
        Some(p) => cross_cst(a, p),
        None => cross(
            a,
            [
                S::param(dh.pstar[0]),
                S::param(dh.pstar[1]),
                S::param(dh.pstar[2]),
            ],
        ),
    }
}

/// `τ = H q̈ + C q̇ (+ g) (+ F)` for joint values `q` (rad), speeds `qd`
/// (rad/s) and accelerations `qdd` (rad/s²), into `tau` (N·m). All slices have
/// the model's DOF length.
pub fn rnea_terms<S: Scalar>(
    model: &RobotModel,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    terms: Terms,
    tau: &mut [S],
) {
    let n = model.dof();
    assert!(
        q.len() == n && qd.len() == n && qdd.len() == n && tau.len() == n,
        "rnea: slices must have the model's DOF length"
    );
    forward_pass(model, data, q, qd, qdd, terms);
    backward_pass(model, data, qd, qdd, terms, tau);
}

/// The forward pass of [`rnea_terms`], base to tip: each link's angular
/// velocity and acceleration and the linear acceleration of its frame origin
/// and centre of mass, in link coordinates; leaves the force `m a_c` and the
/// moment `I ω̇ + ω × I ω` on each link in `data.force`, `data.moment` and the
/// joint's `(sin θ, cos θ)` in `data.sc` for the backward pass.
#[inline(always)]
fn forward_pass<S: Scalar>(
    model: &RobotModel,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    terms: Terms,
) {
    // The base is at rest: ω₀ = ω̇₀ = 0, so link 1's angular velocity and
    // acceleration are just Rx(α)ᵀ of the joint's own (Rz(θ)ᵀ leaves z alone),
    // and a vertical gravity vector passes Rz(θ)ᵀ unchanged too — exact, and
    // fewer interval operations.
    let mut w: V3<S> = zero3();
    let mut wd: V3<S> = zero3();
    let g = model.gravity;
    let vertical_gravity = !terms.gravity || (g[0] == 0.0 && g[1] == 0.0);
    let mut vd: V3<S> = if terms.gravity {
        cst3([-g[0], -g[1], -g[2]])
    } else {
        zero3()
    };
    for (i, link) in model.links.iter().enumerate() {
        let dh = &link.dh;
        let (s, c) = joint_angle(dh, q[i]).sin_cos();
        let (qdi, qddi) = (qd[i], qdd[i]);
        // ω_i = Rᵀ(ω_{i-1} + z q̇_i);  ω̇_i = Rᵀ(ω̇_{i-1} + z q̈_i + ω_{i-1} × z q̇_i)
        let (w_new, wd_new) = if i == 0 {
            (
                rx_t(dh, [S::zero(), S::zero(), qdi]),
                rx_t(dh, [S::zero(), S::zero(), qddi]),
            )
        } else {
            (
                rot_t_apply(dh, s, c, [w[0], w[1], w[2] + qdi]),
                rot_t_apply(
                    dh,
                    s,
                    c,
                    [wd[0] + w[1] * qdi, wd[1] - w[0] * qdi, wd[2] + qddi],
                ),
            )
        };
        let vd_rot = if i == 0 && vertical_gravity {
            rx_t(dh, vd)
        } else {
            rot_t_apply(dh, s, c, vd)
        };
        // acceleration of the frame origin: Rᵀ v̇_{i-1} + ω̇ × p* + ω × (ω × p*)
        let wp = cross_pstar(dh, w_new);
        let vd_new = add(add(vd_rot, cross_pstar(dh, wd_new)), cross(w_new, wp));
        // acceleration of the centre of mass
        let acc_com = add(
            add(vd_new, cross_cst(wd_new, link.com)),
            cross(w_new, cross_cst(w_new, link.com)),
        );
        data.force[i] = scale_cst(link.mass, acc_com);
        data.moment[i] = add(
            mat_vec_cst(&link.inertia, wd_new),
            cross(w_new, mat_vec_cst(&link.inertia, w_new)),
        );
        data.sc[i] = (s, c);
        w = w_new;
        wd = wd_new;
        vd = vd_new;
    }
}

/// The backward pass of [`rnea_terms`], tip to base: the force and moment
/// each link transmits to its predecessor, from the link forces of the
/// forward pass, and their components on the joint axes, plus rotor inertia
/// and friction, into `tau` (N·m).
#[inline(always)]
fn backward_pass<S: Scalar>(
    model: &RobotModel,
    data: &Data<S>,
    qd: &[S],
    qdd: &[S],
    terms: Terms,
    tau: &mut [S],
) {
    let n = model.dof();
    let mut f: V3<S> = zero3();
    let mut nn: V3<S> = zero3();
    for i in (0..n).rev() {
        let link = &model.links[i];
        let dh = &link.dh;
        // n_i = R n_{i+1} + p* × R f_{i+1} + (p* + r) × F_i + N_i,  f_i = R f_{i+1} + F_i
        // (with a × k = −k × a for the constant vectors p*, r); the tip link
        // has no successor, so its terms from link i+1 vanish exactly.
        let fi = data.force[i];
        if i + 1 < n {
            // bring link i+1's force and moment into frame i
            let dn = &model.links[i + 1].dh;
            let (sn, cn) = data.sc[i + 1];
            let (fr, nr) = (rot_apply(dn, sn, cn, f), rot_apply(dn, sn, cn, nn));
            let lever = add(
                add(cross_pstar(dh, fr), cross_pstar(dh, fi)),
                cross_cst(fi, link.com),
            );
            nn = add(sub(nr, lever), data.moment[i]);
            f = add(fr, fi);
        } else {
            let lever = add(cross_pstar(dh, fi), cross_cst(fi, link.com));
            nn = sub(data.moment[i], lever);
            f = fi;
        }
        let mut t = joint_axis_component(dh, nn);
        let m = &link.motor;
        t += qdd[i].mul_f64(m.inertia * m.gear_ratio * m.gear_ratio);
        if terms.friction && model.friction {
            t += friction_torque(m, qd[i]);
        }
        tau[i] = t;
    }
}

/// The full inverse dynamics `τ = H(q) q̈ + C(q, q̇) q̇ + F(q̇) + g(q)`, N·m.
pub fn rnea<S: Scalar>(
    model: &RobotModel,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    qdd: &[S],
    tau: &mut [S],
) {
    rnea_terms(model, data, q, qd, qdd, Terms::ALL, tau)
}

/// The gravity torque `g(q)`, N·m.
pub fn gravity_torque<S: Scalar>(model: &RobotModel, data: &mut Data<S>, q: &[S], tau: &mut [S]) {
    let zeros = std::mem::take(&mut data.zeros);
    rnea_terms(
        model,
        data,
        q,
        &zeros,
        &zeros,
        Terms {
            gravity: true,
            friction: false,
        },
        tau,
    );
    data.zeros = zeros;
}

/// The Coriolis and centrifugal torque `C(q, q̇) q̇`, N·m.
pub fn coriolis_torque<S: Scalar>(
    model: &RobotModel,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    tau: &mut [S],
) {
    let zeros = std::mem::take(&mut data.zeros);
    rnea_terms(model, data, q, qd, &zeros, Terms::INERTIAL, tau);
    data.zeros = zeros;
}

/// The bias torque `C(q, q̇) q̇ + F(q̇) + g(q)` (everything but `H q̈`), N·m.
pub fn bias_torque<S: Scalar>(
    model: &RobotModel,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    tau: &mut [S],
) {
    let zeros = std::mem::take(&mut data.zeros);
    rnea_terms(model, data, q, qd, &zeros, Terms::ALL, tau);
    data.zeros = zeros;
}
