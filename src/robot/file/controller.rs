//! The robot file's `[controller]` and the state uncertainties checked and
//! turned into a [`Controller`] and [`StateUncertainty`]s: positive gains, a
//! stable PID (Routh–Hurwitz), non-negative model and measurement errors, and
//! a minor cycle short enough for the sampled-data bound (`docs/maths.md` §3:
//! it divides by `1 − Kv·T_s`). Each check names its field
//! (`controller.ki[2]`), in the order of the file.

use super::check::Check;
use super::schema::{FileController, FileUncertainty};
use crate::robot::{ControlLaw, Controller, RobotFileError, StateUncertainty};

/// The longest minor cycle a robot file may declare, s.
pub const MAX_SAMPLE_TIME: f64 = 0.05;

/// The largest `Kv·T_s` (velocity gain times minor cycle) accepted: the
/// sampled-data bound divides by `1 − Kv·T_s`.
pub const MAX_KV_SAMPLE: f64 = 0.5;

/// The controller of `c` for `n` joints: gains `kp` (1/s²), `kv` (1/s), `ki`
/// (1/s³, PID only), model error (N·m), minor cycle (s), measurement error.
pub(super) fn controller(
    ck: &Check<'_>,
    c: &FileController,
    n: usize,
) -> Result<Controller, RobotFileError> {
    let kp = ck.per_joint("controller.kp", &c.kp, n, |fl, x| ck.positive(fl, x))?;
    let kv = ck.per_joint("controller.kv", &c.kv, n, |fl, x| ck.positive(fl, x))?;
    let ki = integral_gains(ck, c, n, &kp, &kv)?;
    let model_error = ck.per_joint("controller.model_error", &c.model_error, n, |fl, x| {
        ck.nonneg(fl, x)
    })?;
    let sample_time = sample_time(ck, c.sample_time, &kv)?;
    let measurement_error =
        state_uncertainty(ck, "controller.measurement_error", &c.measurement_error, n)?;
    Ok(Controller {
        law: c.law,
        kp,
        kv,
        ki,
        model_error,
        sample_time,
        measurement_error,
    })
}

/// The integral gains: zeros for a PD law (which must not give them), and
/// for a PID law positive gains that keep the error dynamics stable.
fn integral_gains(
    ck: &Check<'_>,
    c: &FileController,
    n: usize,
    kp: &[f64],
    kv: &[f64],
) -> Result<Vec<f64>, RobotFileError> {
    let ki = match (c.law, &c.ki) {
        (ControlLaw::Pd, None) => vec![0.0; n],
        (ControlLaw::Pd, Some(_)) => {
            return Err(ck.fail("controller.ki", "only allowed with law = \"pid\""));
        }
        (ControlLaw::Pid, None) => {
            return Err(ck.fail("controller.ki", "required with law = \"pid\""));
        }
        (ControlLaw::Pid, Some(ki)) => {
            let ki = ck.per_joint("controller.ki", ki, n, |fl, x| ck.positive(fl, x))?;
            // Routh–Hurwitz for s³ + Kv s² + Kp s + Ki: stable iff Kv·Kp > Ki.
            for j in 0..n {
                if kv[j] * kp[j] <= ki[j] {
                    return Err(ck.fail(
                        format!("controller.ki[{j}]"),
                        format!(
                            "the PID error dynamics are unstable: need kv*kp > ki, got {}*{} <= {}",
                            kv[j], kp[j], ki[j]
                        ),
                    ));
                }
            }
            ki
        }
    };
    Ok(ki)
}

/// The minor cycle (s): at most [`MAX_SAMPLE_TIME`], and `Kv·T_s` at most
/// [`MAX_KV_SAMPLE`] for every joint's `kv`.
fn sample_time(ck: &Check<'_>, sample_time: f64, kv: &[f64]) -> Result<f64, RobotFileError> {
    let sample_time = ck.nonneg("controller.sample_time", sample_time)?;
    if sample_time > MAX_SAMPLE_TIME {
        return Err(ck.fail(
            "controller.sample_time",
            format!("must be at most {MAX_SAMPLE_TIME} s, got {sample_time}"),
        ));
    }
    for (j, &g) in kv.iter().enumerate() {
        // the sampled-data bound needs Kv·T_s < 1; half of that keeps it useful
        if g * sample_time > MAX_KV_SAMPLE {
            return Err(ck.fail(
                "controller.sample_time",
                format!(
                    "too long for kv[{j}] = {g}: need kv·sample_time <= {MAX_KV_SAMPLE}, got {}",
                    g * sample_time
                ),
            ));
        }
    }
    Ok(sample_time)
}

/// The half-widths of a state's error in the table `table` (`q` rad, `qd`
/// rad/s, one non-negative value per joint).
pub(super) fn state_uncertainty(
    ck: &Check<'_>,
    table: &str,
    u: &FileUncertainty,
    n: usize,
) -> Result<StateUncertainty, RobotFileError> {
    let q = ck.per_joint(&format!("{table}.q"), &u.q, n, |fl, x| ck.nonneg(fl, x))?;
    let qd = ck.per_joint(&format!("{table}.qd"), &u.qd, n, |fl, x| ck.nonneg(fl, x))?;
    Ok(StateUncertainty { q, qd })
}
