//! The human ⇄ its message: the light curtains behind which a person may be
//! (paper eq. 7, `docs/maths.md` §5), a curtain's normal a 3-vector of exactly
//! 3 values (`docs/contract.md` §8).

use super::fields::{ConvertError, each, vec3, within};
use crate::service::proto::v1 as pb;
use crate::verify::{Human, LightCurtain};

impl From<&LightCurtain> for pb::LightCurtain {
    fn from(c: &LightCurtain) -> Self {
        let LightCurtain {
            normal,
            offset,
            since_interrupted,
        } = c;
        pb::LightCurtain {
            normal: normal.to_vec(),
            offset: *offset,
            since_interrupted: *since_interrupted,
        }
    }
}

impl TryFrom<pb::LightCurtain> for LightCurtain {
    type Error = ConvertError;
    fn try_from(m: pb::LightCurtain) -> Result<Self, ConvertError> {
        let pb::LightCurtain {
            normal,
            offset,
            since_interrupted,
        } = m;
        Ok(LightCurtain {
            normal: vec3("normal", normal)?,
            offset,
            since_interrupted,
        })
    }
}

impl From<&Human> for pb::Human {
    fn from(h: &Human) -> Self {
        let Human {
            light_curtains,
            v_max,
            response_time,
        } = h;
        pb::Human {
            light_curtains: light_curtains.iter().map(pb::LightCurtain::from).collect(),
            v_max: *v_max,
            response_time: *response_time,
        }
    }
}

impl TryFrom<pb::Human> for Human {
    type Error = ConvertError;
    fn try_from(m: pb::Human) -> Result<Self, ConvertError> {
        let pb::Human {
            light_curtains,
            v_max,
            response_time,
        } = m;
        Ok(Human {
            light_curtains: each(light_curtains).map_err(|e| within("light_curtains", e))?,
            v_max,
            response_time,
        })
    }
}
