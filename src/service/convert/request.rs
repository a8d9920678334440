//! The request ⇄ its message: `VerifyRequest` and its parts other than the
//! human (the measured state, its uncertainty, the candidates, the options).
//! `state`, `committed` and `human` are required, absent options are the
//! defaults (`docs/contract.md` §2 and §8).

use super::fields::{ConvertError, each, joint_values, joint_vector, optional, required, within};
use crate::robot::StateUncertainty;
use crate::service::proto::v1 as pb;
use crate::verify::{Candidate, MeasuredState, Options, VerifyRequest};

impl From<&MeasuredState> for pb::MeasuredState {
    fn from(s: &MeasuredState) -> Self {
        let MeasuredState {
            q,
            qd,
            integral,
            sample_phase,
        } = s;
        pb::MeasuredState {
            q: q.clone(),
            qd: qd.clone(),
            integral: joint_vector(integral),
            sample_phase: *sample_phase,
        }
    }
}

impl TryFrom<pb::MeasuredState> for MeasuredState {
    type Error = ConvertError;
    fn try_from(m: pb::MeasuredState) -> Result<Self, ConvertError> {
        let pb::MeasuredState {
            q,
            qd,
            integral,
            sample_phase,
        } = m;
        Ok(MeasuredState {
            q,
            qd,
            integral: joint_values(integral),
            sample_phase,
        })
    }
}

impl From<&StateUncertainty> for pb::StateUncertainty {
    fn from(u: &StateUncertainty) -> Self {
        let StateUncertainty { q, qd } = u;
        pb::StateUncertainty {
            q: q.clone(),
            qd: qd.clone(),
        }
    }
}

impl TryFrom<pb::StateUncertainty> for StateUncertainty {
    type Error = ConvertError;
    fn try_from(m: pb::StateUncertainty) -> Result<Self, ConvertError> {
        let pb::StateUncertainty { q, qd } = m;
        Ok(StateUncertainty { q, qd })
    }
}

impl From<&Candidate> for pb::Candidate {
    fn from(c: &Candidate) -> Self {
        let Candidate {
            name,
            trajectory,
            stop,
        } = c;
        pb::Candidate {
            name: name.clone(),
            trajectory: trajectory.as_ref().map(pb::Trajectory::from),
            stop: *stop,
        }
    }
}

impl TryFrom<pb::Candidate> for Candidate {
    type Error = ConvertError;
    /// A candidate with neither trajectory nor stop passes (validation names it).
    fn try_from(m: pb::Candidate) -> Result<Self, ConvertError> {
        let pb::Candidate {
            name,
            trajectory,
            stop,
        } = m;
        Ok(Candidate {
            name,
            trajectory: optional("trajectory", trajectory)?,
            stop,
        })
    }
}

impl From<&Options> for pb::Options {
    fn from(o: &Options) -> Self {
        let Options { include_sets } = o;
        pb::Options {
            include_sets: *include_sets,
        }
    }
}

impl TryFrom<pb::Options> for Options {
    type Error = ConvertError;
    fn try_from(m: pb::Options) -> Result<Self, ConvertError> {
        let pb::Options { include_sets } = m;
        Ok(Options { include_sets })
    }
}

impl From<&VerifyRequest> for pb::VerifyRequest {
    /// Every optional part is present in the message exactly when it is in
    /// the request.
    fn from(r: &VerifyRequest) -> Self {
        let VerifyRequest {
            state,
            state_uncertainty,
            committed,
            candidates,
            human,
            options,
        } = r;
        pb::VerifyRequest {
            state: Some(state.into()),
            state_uncertainty: state_uncertainty.as_ref().map(pb::StateUncertainty::from),
            committed: Some(committed.into()),
            candidates: candidates.iter().map(pb::Candidate::from).collect(),
            human: Some(human.into()),
            options: Some(options.into()),
        }
    }
}

impl TryFrom<pb::VerifyRequest> for VerifyRequest {
    type Error = ConvertError;
    /// `state`, `committed` and `human` are required (``missing field
    /// `human` ``); absent options are the defaults.
    fn try_from(m: pb::VerifyRequest) -> Result<Self, ConvertError> {
        let pb::VerifyRequest {
            state,
            state_uncertainty,
            committed,
            candidates,
            human,
            options,
        } = m;
        Ok(VerifyRequest {
            state: required("state", state)?,
            state_uncertainty: optional("state_uncertainty", state_uncertainty)?,
            committed: required("committed", committed)?,
            candidates: each(candidates).map_err(|e| within("candidates", e))?,
            human: required("human", human)?,
            options: optional("options", options)?.unwrap_or_default(),
        })
    }
}
