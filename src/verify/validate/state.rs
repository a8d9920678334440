//! The measured state's checks (`docs/contract.md` §2, "What the drive must
//! do"): the PID integrator the drive uses, the drive's sample phase against
//! what the robot file says of its clock, and the state's uncertainty, at
//! least the robot file's floor per joint.

use super::{ValidationError, joint_vector};
use crate::robot::{ControlLaw, Controller, StateUncertainty};

/// The controller's integrated error of the state (`n` joints): required
/// for PID, omitted or zero for PD (then zero).
pub(super) fn integral(
    given: Option<&Vec<f64>>,
    law: ControlLaw,
    n: usize,
) -> Result<Vec<f64>, ValidationError> {
    Ok(match (given, law) {
        (Some(v), ControlLaw::Pid) => {
            joint_vector("state.integral", v, n, false)?;
            v.clone()
        }
        (None, ControlLaw::Pid) => {
            return Err(ValidationError::new(
                "state.integral",
                "required: the robot runs PID computed torque",
            ));
        }
        (Some(v), ControlLaw::Pd) => {
            joint_vector("state.integral", v, n, false)?;
            if v.iter().any(|&x| x != 0.0) {
                return Err(ValidationError::new(
                    "state.integral",
                    "must be omitted (or zero): the robot runs PD computed torque",
                ));
            }
            vec![0.0; n]
        }
        (None, ControlLaw::Pd) => vec![0.0; n],
    })
}

/// The state's uncertainty `(u_q, u_q̇)` (`n` joints): the request's, at least
/// the robot file's `floor` per joint, or the floor itself when absent.
pub(super) fn uncertainty(
    given: Option<&StateUncertainty>,
    floor: &StateUncertainty,
    n: usize,
) -> Result<(Vec<f64>, Vec<f64>), ValidationError> {
    let Some(u) = given else {
        return Ok((floor.q.clone(), floor.qd.clone()));
    };
    joint_vector("state_uncertainty.q", &u.q, n, true)?;
    joint_vector("state_uncertainty.qd", &u.qd, n, true)?;
    for (name, given, least, unit) in [
        ("q", &u.q, &floor.q, "rad"),
        ("qd", &u.qd, &floor.qd, "rad/s"),
    ] {
        if let Some(j) = (0..n).find(|&j| given[j] < least[j]) {
            return Err(ValidationError::new(
                format!("state_uncertainty.{name}[{j}]"),
                format!(
                    "must be at least the robot file's state_uncertainty.{name}[{j}] = {} {unit}, got {}",
                    least[j], given[j]
                ),
            ));
        }
    }
    Ok((u.q.clone(), u.qd.clone()))
}

/// The drive's sample phase `φ` (s from its last sample to `t_k`) of the
/// request, against the drive `ctl`: a drive synchronised to the major cycle
/// samples at `t_k` (absent or 0); any other must state `φ ∈ [0, T_s)`; only
/// `φ = 0` is modelled yet — a phase the verifier cannot prove is refused,
/// never verified as 0.
pub(super) fn sample_phase(given: Option<f64>, ctl: &Controller) -> Result<(), ValidationError> {
    const FIELD: &str = "state.sample_phase";
    let Some(phi) = given else {
        if ctl.synchronised {
            return Ok(());
        }
        return Err(ValidationError::new(
            FIELD,
            "required: the robot file's drive is not synchronised to the major cycle \
             (controller.synchronised = false)",
        ));
    };
    let ts = ctl.sample_time;
    if !phi.is_finite() || phi < 0.0 || (ts > 0.0 && phi >= ts) {
        return Err(ValidationError::new(
            FIELD,
            format!("must be finite and in [0, {ts}) s (the drive's sample_time), got {phi}"),
        ));
    }
    if phi == 0.0 {
        return Ok(());
    }
    if ctl.synchronised || ts == 0.0 {
        return Err(ValidationError::new(
            FIELD,
            format!(
                "must be 0 or omitted: the robot file's drive samples at t_k \
                 (synchronised, or a continuous law), got {phi}"
            ),
        ));
    }
    Err(ValidationError::new(
        FIELD,
        format!(
            "{phi} s: a drive sampling off t_k is not modelled by this verifier yet; \
             only a phase of 0 is verified"
        ),
    ))
}
