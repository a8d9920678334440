//! Trajectories ⇄ their messages: `Piece` and `Trajectory`, passed through
//! unchanged (not validated; `docs/contract.md` §2, the request).

use super::fields::{ConvertError, each, within};
use crate::service::proto::v1 as pb;
use crate::trajectory::{Piece, Trajectory};

impl From<&Piece> for pb::Piece {
    fn from(p: &Piece) -> Self {
        let Piece { duration, coeffs } = p;
        pb::Piece {
            duration: *duration,
            coeffs: coeffs
                .iter()
                .map(|row| pb::Coefficients { c: row.clone() })
                .collect(),
        }
    }
}

impl TryFrom<pb::Piece> for Piece {
    type Error = ConvertError;
    /// Unchanged (not validated).
    fn try_from(m: pb::Piece) -> Result<Self, ConvertError> {
        let pb::Piece { duration, coeffs } = m;
        Ok(Piece::new(
            duration,
            coeffs.into_iter().map(|pb::Coefficients { c }| c).collect(),
        ))
    }
}

impl From<&Trajectory> for pb::Trajectory {
    fn from(t: &Trajectory) -> Self {
        let Trajectory { pieces } = t;
        pb::Trajectory {
            pieces: pieces.iter().map(pb::Piece::from).collect(),
        }
    }
}

impl TryFrom<pb::Trajectory> for Trajectory {
    type Error = ConvertError;
    /// Unchanged (not validated).
    fn try_from(m: pb::Trajectory) -> Result<Self, ConvertError> {
        let pb::Trajectory { pieces } = m;
        Ok(Trajectory::new(
            each(pieces).map_err(|e| within("pieces", e))?,
        ))
    }
}
