//! The robot file's `[controller]` and the state uncertainties checked and
//! turned into a [`Controller`] and [`StateUncertainty`]s: positive gains, a
//! stable PID (Routh–Hurwitz), non-negative model error, a minor cycle short
//! enough for the sampled-data bound (`docs/maths.md` §3: it divides by
//! `1 − Kv·T_s`), the drive's delay, clock and filter, and its measurement,
//! from which the measurement error is derived. Each check names its field
//! (`controller.ki[2]`), in the order of the file.

use super::check::Check;
use super::schema::{FileController, FileUncertainty};
use crate::interval::Interval;
use crate::robot::{
    ControlLaw, Controller, Measurement, RobotFileError, StateUncertainty, TorqueFilter,
    VelocityEstimate,
};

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
    check_timing(ck, c, sample_time)?;
    if c.measurement_error.is_some() {
        return Err(ck.fail(
            "controller.measurement_error",
            "replaced by [controller.measurement] (encoder_resolution and velocity), \
             from which the error is derived",
        ));
    }
    let measurement = measurement(ck, &c.measurement, n, sample_time)?;
    Ok(Controller {
        law: c.law,
        kp,
        kv,
        ki,
        model_error,
        sample_time,
        delay: c.delay,
        synchronised: c.synchronised,
        filter: c.filter.clone(),
        measurement_error: measurement_error(&measurement, sample_time),
        measurement,
    })
}

/// `delay`, `synchronised` and `filter` checked against the minor cycle
/// `sample_time` (s): a continuous law (0) has no samples to delay or to
/// misalign; a filter's time constant is finite and positive.
fn check_timing(
    ck: &Check<'_>,
    c: &FileController,
    sample_time: f64,
) -> Result<(), RobotFileError> {
    if sample_time == 0.0 && c.delay != 0 {
        return Err(ck.fail(
            "controller.delay",
            format!(
                "must be 0 for a continuous law (sample_time = 0), got {}",
                c.delay
            ),
        ));
    }
    if sample_time == 0.0 && !c.synchronised {
        return Err(ck.fail(
            "controller.synchronised",
            "must be true for a continuous law (sample_time = 0): it has no sample clock",
        ));
    }
    if let TorqueFilter::FirstOrder { time_constant } = c.filter {
        ck.positive("controller.filter.first_order.time_constant", time_constant)?;
    }
    Ok(())
}

/// `[controller.measurement]` checked for `n` joints and the minor cycle
/// `sample_time` (s): one non-negative encoder count per joint; a declared
/// velocity bound per joint with its source, or a backward difference (which
/// needs samples).
fn measurement(
    ck: &Check<'_>,
    m: &Measurement,
    n: usize,
    sample_time: f64,
) -> Result<Measurement, RobotFileError> {
    let encoder_resolution = ck.per_joint(
        "controller.measurement.encoder_resolution",
        &m.encoder_resolution,
        n,
        |fl, x| ck.nonneg(fl, x),
    )?;
    let velocity = match &m.velocity {
        VelocityEstimate::BackwardDifference if sample_time == 0.0 => {
            return Err(ck.fail(
                "controller.measurement.velocity",
                "backward_difference needs a sampled drive (sample_time > 0)",
            ));
        }
        VelocityEstimate::BackwardDifference => VelocityEstimate::BackwardDifference,
        VelocityEstimate::Declared { error, source } => {
            let error = ck.per_joint(
                "controller.measurement.velocity.declared.error",
                error,
                n,
                |fl, x| ck.nonneg(fl, x),
            )?;
            if source.trim().is_empty() {
                return Err(ck.fail(
                    "controller.measurement.velocity.declared.source",
                    "must say where the bound comes from (a data sheet, a measurement)",
                ));
            }
            VelocityEstimate::Declared {
                error,
                source: source.clone(),
            }
        }
    };
    Ok(Measurement {
        encoder_resolution,
        velocity,
    })
}

/// The error of the state the drive's law sees, from its measurement `m`
/// and minor cycle `sample_time` (s): a position within one count `r`; a
/// velocity within the declared bound, or — backward difference — the
/// quantisation `2r/T_s` of two readings (rounded up; the lag is not in it).
fn measurement_error(m: &Measurement, sample_time: f64) -> StateUncertainty {
    let q = m.encoder_resolution.clone();
    let qd = match &m.velocity {
        VelocityEstimate::Declared { error, .. } => error.clone(),
        VelocityEstimate::BackwardDifference => q
            .iter()
            .map(|&r| (Interval::point(2.0 * r) / Interval::point(sample_time)).hi())
            .collect(),
    };
    StateUncertainty { q, qd }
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
