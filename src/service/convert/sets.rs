//! Reachable sets ⇄ their messages (`include_sets`): per time interval the
//! joint boxes and the links' zonotopes in Cartesian space (paper eq. 6,
//! `docs/maths.md` §4; on the wire `docs/contract.md` §5 and §8).

use super::fields::{ConvertError, each, joint_values, joint_vector, to_usize, vec3, within};
use crate::service::proto::v1 as pb;
use crate::verify::{LinkSet, ReachableSet};

impl From<&LinkSet> for pb::LinkSet {
    fn from(l: &LinkSet) -> Self {
        let LinkSet {
            link,
            center,
            generators,
        } = l;
        pb::LinkSet {
            link: u32::try_from(*link).unwrap_or(u32::MAX),
            center: center.to_vec(),
            generators: generators
                .iter()
                .map(|&[x, y, z]| pb::Vector3 { x, y, z })
                .collect(),
        }
    }
}

impl TryFrom<pb::LinkSet> for LinkSet {
    type Error = ConvertError;
    fn try_from(m: pb::LinkSet) -> Result<Self, ConvertError> {
        let pb::LinkSet {
            center,
            generators,
            link,
        } = m;
        Ok(LinkSet {
            link: to_usize("link", u64::from(link))?,
            center: vec3("center", center)?,
            generators: generators
                .into_iter()
                .map(|pb::Vector3 { x, y, z }| [x, y, z])
                .collect(),
        })
    }
}

impl From<&ReachableSet> for pb::ReachableSet {
    fn from(s: &ReachableSet) -> Self {
        let ReachableSet {
            t0,
            t1,
            q_lo,
            q_hi,
            qd_lo,
            qd_hi,
            tau_lo,
            tau_hi,
            nu_lo,
            nu_hi,
            links,
        } = s;
        pb::ReachableSet {
            t0: *t0,
            t1: *t1,
            q_lo: q_lo.clone(),
            q_hi: q_hi.clone(),
            qd_lo: qd_lo.clone(),
            qd_hi: qd_hi.clone(),
            tau_lo: joint_vector(tau_lo),
            tau_hi: joint_vector(tau_hi),
            nu_lo: nu_lo.clone(),
            nu_hi: nu_hi.clone(),
            links: links.iter().map(pb::LinkSet::from).collect(),
        }
    }
}

impl TryFrom<pb::ReachableSet> for ReachableSet {
    type Error = ConvertError;
    fn try_from(m: pb::ReachableSet) -> Result<Self, ConvertError> {
        let pb::ReachableSet {
            t0,
            t1,
            q_lo,
            q_hi,
            qd_lo,
            qd_hi,
            tau_lo,
            tau_hi,
            nu_lo,
            nu_hi,
            links,
        } = m;
        Ok(ReachableSet {
            t0,
            t1,
            q_lo,
            q_hi,
            qd_lo,
            qd_hi,
            tau_lo: joint_values(tau_lo),
            tau_hi: joint_values(tau_hi),
            nu_lo,
            nu_hi,
            links: each(links).map_err(|e| within("links", e))?,
        })
    }
}
