//! Fixtures shared by the unit tests of this folder (tests only).

use super::{Piece, Trajectory};

/// Two pieces, two joints, C² at the join at t = 0.5:
/// piece 0: q0 = τ², q1 = 1 − τ; piece 1 continues q0 = 0.25 + τ + τ², q1 = 0.5 − τ.
pub(super) fn two_pieces() -> Trajectory {
    Trajectory::new(vec![
        Piece::new(0.5, vec![vec![0.0, 0.0, 1.0], vec![1.0, -1.0]]),
        Piece::new(0.25, vec![vec![0.25, 1.0, 1.0], vec![0.5, -1.0]]),
    ])
}
