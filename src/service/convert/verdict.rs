//! The response ⇄ its message: `VerifyResponse`, one `Verdict` per candidate
//! (Def. 3's answer, `docs/maths.md` §8), its `Reason` (an enum on the wire,
//! `REASON_UNSPECIFIED` refused) and torque bounds (`docs/contract.md` §5
//! and §8).

use super::fields::{ConvertError, each, optional, to_usize, within};
use crate::service::proto::v1 as pb;
use crate::verify::{Reason, TorqueBounds, Verdict, VerifyResponse};

impl From<Reason> for pb::Reason {
    fn from(r: Reason) -> Self {
        match r {
            Reason::Ok => pb::Reason::Ok,
            Reason::Collision => pb::Reason::Collision,
            Reason::JointLimit => pb::Reason::JointLimit,
            Reason::VelocityLimit => pb::Reason::VelocityLimit,
            Reason::TorqueLimit => pb::Reason::TorqueLimit,
            Reason::NoStop => pb::Reason::NoStop,
            Reason::SamplingLimit => pb::Reason::SamplingLimit,
        }
    }
}

impl TryFrom<pb::Reason> for Reason {
    type Error = ConvertError;
    /// `REASON_UNSPECIFIED` is refused (a verdict always has a reason).
    fn try_from(r: pb::Reason) -> Result<Self, ConvertError> {
        Ok(match r {
            pb::Reason::Unspecified => {
                return Err(ConvertError::new(
                    "",
                    "unknown reason 0 (REASON_UNSPECIFIED)",
                ));
            }
            pb::Reason::Ok => Reason::Ok,
            pb::Reason::Collision => Reason::Collision,
            pb::Reason::JointLimit => Reason::JointLimit,
            pb::Reason::VelocityLimit => Reason::VelocityLimit,
            pb::Reason::TorqueLimit => Reason::TorqueLimit,
            pb::Reason::NoStop => Reason::NoStop,
            pb::Reason::SamplingLimit => Reason::SamplingLimit,
        })
    }
}

/// A reason from its enum value on the wire (values this version does not
/// know are refused).
pub(super) fn reason(value: i32) -> Result<Reason, ConvertError> {
    let r = pb::Reason::try_from(value)
        .map_err(|_| ConvertError::new("reason", format!("unknown reason {value}")))?;
    Reason::try_from(r).map_err(|e| within("reason", e))
}

impl From<&TorqueBounds> for pb::TorqueBounds {
    fn from(t: &TorqueBounds) -> Self {
        let TorqueBounds { lo, hi } = t;
        pb::TorqueBounds {
            lo: lo.clone(),
            hi: hi.clone(),
        }
    }
}

impl TryFrom<pb::TorqueBounds> for TorqueBounds {
    type Error = ConvertError;
    fn try_from(m: pb::TorqueBounds) -> Result<Self, ConvertError> {
        let pb::TorqueBounds { lo, hi } = m;
        Ok(TorqueBounds { lo, hi })
    }
}

impl From<&Verdict> for pb::Verdict {
    /// `sets: None` (not requested) is an empty `sets` list.
    fn from(v: &Verdict) -> Self {
        let Verdict {
            name,
            safe,
            reason,
            violation_time,
            braking_time,
            stationary_time,
            clearance,
            torque_bounds,
            stop,
            sets,
        } = v;
        pb::Verdict {
            name: name.clone(),
            safe: *safe,
            reason: pb::Reason::from(*reason) as i32,
            violation_time: *violation_time,
            braking_time: *braking_time,
            stationary_time: *stationary_time,
            clearance: *clearance,
            torque_bounds: torque_bounds.as_ref().map(pb::TorqueBounds::from),
            stop: stop.as_ref().map(pb::Trajectory::from),
            sets: sets
                .as_deref()
                .unwrap_or_default()
                .iter()
                .map(pb::ReachableSet::from)
                .collect(),
        }
    }
}

impl TryFrom<pb::Verdict> for Verdict {
    type Error = ConvertError;
    /// An empty `sets` list is `None` (the verifier returns at least one set
    /// per verdict when sets are requested).
    fn try_from(m: pb::Verdict) -> Result<Self, ConvertError> {
        let pb::Verdict {
            name,
            safe,
            reason: value,
            violation_time,
            braking_time,
            stationary_time,
            clearance,
            torque_bounds,
            stop,
            sets,
        } = m;
        Ok(Verdict {
            name,
            safe,
            reason: reason(value)?,
            violation_time,
            braking_time,
            stationary_time,
            clearance,
            torque_bounds: optional("torque_bounds", torque_bounds)?,
            stop: optional("stop", stop)?,
            sets: if sets.is_empty() {
                None
            } else {
                Some(each(sets).map_err(|e| within("sets", e))?)
            },
        })
    }
}

impl From<&VerifyResponse> for pb::VerifyResponse {
    fn from(r: &VerifyResponse) -> Self {
        let VerifyResponse {
            selected,
            verdicts,
            compute_us,
        } = r;
        pb::VerifyResponse {
            // at most `max_candidates` verdicts: always fits
            selected: selected.map(|s| u32::try_from(s).unwrap_or(u32::MAX)),
            verdicts: verdicts.iter().map(pb::Verdict::from).collect(),
            compute_us: *compute_us,
        }
    }
}

impl TryFrom<pb::VerifyResponse> for VerifyResponse {
    type Error = ConvertError;
    /// Errors name the field (`verdicts[0].reason: unknown reason 0`); a
    /// `selected` beyond the verdicts is refused.
    fn try_from(m: pb::VerifyResponse) -> Result<Self, ConvertError> {
        let pb::VerifyResponse {
            selected,
            verdicts,
            compute_us,
        } = m;
        let verdicts: Vec<Verdict> = each(verdicts).map_err(|e| within("verdicts", e))?;
        let selected = selected
            .map(|s| to_usize("selected", u64::from(s)))
            .transpose()?;
        if let Some(s) = selected
            && s >= verdicts.len()
        {
            return Err(ConvertError::new(
                "selected",
                format!("{s} out of range for {} verdicts", verdicts.len()),
            ));
        }
        Ok(VerifyResponse {
            selected,
            verdicts,
            compute_us,
        })
    }
}
