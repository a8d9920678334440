//! [`Timeline`]: a trajectory located in global time and parsed once — the
//! verifier's main input (`docs/design.md` §4): per time interval of the
//! reachable-set computation, the sound ranges of `q`, `q̇`, `q̈` of every
//! piece that may be active, each over that piece's share of the window
//! (`docs/maths.md` §1, `q_des(I_k)`).
//!
//! The start of piece `i` is carried as an outward-rounded [`Interval`]
//! enclosing the exact sum of the earlier durations, and a piece's local
//! window is computed from it with outward rounding and clipped to
//! `[0, duration]`, as for [`Trajectory::derivative_ranges`]: it contains
//! every true local time.

use crate::interval::Interval;

use super::error::TrajectoryError;
use super::piecewise::{StateRanges, Trajectory, checked_duration};
use super::polynomial::Polynomial;

/// One piece's ranges as [`Timeline::visit_piece_ranges`] lends them: per
/// joint, position (rad), velocity (rad/s), acceleration (rad/s²); a slice is
/// empty when that derivative was not asked for.
#[derive(Debug, Clone, Copy)]
pub struct PieceRanges<'a> {
    /// Range of each joint's position (rad).
    pub q: &'a [Interval],
    /// Range of each joint's velocity (rad/s).
    pub qd: &'a [Interval],
    /// Range of each joint's acceleration (rad/s²).
    pub qdd: &'a [Interval],
}

/// Joints whose ranges [`Timeline::visit_piece_ranges`] keeps on the stack
/// (more take one allocation per call).
const STACK_JOINTS: usize = 16;

/// A trajectory with its pieces located in global time once (start times as
/// enclosures of the exact sums of durations) and its rows parsed once into
/// [`Polynomial`]s, for repeated range queries without re-summing or
/// re-parsing: nothing downstream of [`Timeline::new`] can meet a malformed
/// row. [`Timeline::piece_ranges`] keeps the pieces apart, so a discontinuous
/// acceleration at a join (a stop starting from an accelerating state) does
/// not smear one piece's values over the other's time.
#[derive(Clone, Debug)]
pub struct Timeline {
    traj: Trajectory,
    starts: Vec<Interval>,
    end: Interval,
    /// `polys[i][j]`: joint `j`'s polynomial on piece `i`.
    polys: Vec<Vec<Polynomial>>,
}

impl Timeline {
    /// Locates and parses the pieces of `traj`; errors, naming the field
    /// (`pieces[i].duration`, `pieces[i].coeffs[j]`, `pieces[i].coeffs[j][k]`),
    /// on no pieces, a bad duration or a row that is not a polynomial.
    pub fn new(traj: Trajectory) -> Result<Self, TrajectoryError> {
        if traj.pieces.is_empty() {
            return Err(TrajectoryError::NoPieces {
                field: "pieces".into(),
            });
        }
        let mut starts = Vec::with_capacity(traj.pieces.len());
        let mut polys = Vec::with_capacity(traj.pieces.len());
        let mut s = Interval::ZERO;
        for (i, p) in traj.pieces.iter().enumerate() {
            starts.push(s);
            s += Interval::point(checked_duration(p, i)?);
            let rows = p.coeffs.iter().enumerate().map(|(j, row)| {
                Polynomial::new(row).map_err(|mut e| {
                    let at = e.field().strip_prefix("coeffs").unwrap_or("").to_string();
                    *e.field_mut() = format!("pieces[{i}].coeffs[{j}]{at}");
                    e
                })
            });
            polys.push(rows.collect::<Result<Vec<_>, _>>()?);
        }
        Ok(Timeline {
            traj,
            starts,
            end: s,
            polys,
        })
    }

    /// The trajectory.
    pub fn trajectory(&self) -> &Trajectory {
        &self.traj
    }

    /// Piece `i`'s polynomials, one per joint.
    pub fn polynomials(&self, i: usize) -> &[Polynomial] {
        &self.polys[i]
    }

    /// An enclosure of the exact start time of piece `i`, s.
    pub fn start(&self, i: usize) -> Interval {
        self.starts[i]
    }

    /// An enclosure of the exact end time, s.
    pub fn end(&self) -> Interval {
        self.end
    }

    /// Sound ranges of `q`, `qd`, `qdd` over global times `[ta, tb]` (s), one
    /// entry per piece that may be active then, each over that piece's share of
    /// the window only. Together they cover every instant of `[ta, tb]` that
    /// lies in the trajectory; times past the end get the end state.
    pub fn piece_ranges(&self, ta: f64, tb: f64) -> Vec<StateRanges> {
        self.piece_ranges_of(ta, tb, [true; 3])
    }

    /// [`Timeline::piece_ranges`] of the derivatives `want = [q, qd, qdd]`
    /// only; the others are left empty (the Bernstein ranges are most of the
    /// cost, and the velocity checks need `qd` alone).
    pub fn piece_ranges_of(&self, ta: f64, tb: f64, want: [bool; 3]) -> Vec<StateRanges> {
        let mut out = Vec::with_capacity(2);
        self.visit_piece_ranges(ta, tb, want, |_, r| {
            out.push(StateRanges {
                q: r.q.to_vec(),
                qd: r.qd.to_vec(),
                qdd: r.qdd.to_vec(),
            })
        });
        out
    }

    /// [`Timeline::piece_ranges_of`] without allocating (for the verifier's
    /// hot loop): calls `f(p, ranges)` for the `p`-th piece that may be active
    /// in `[ta, tb]` (s), in time order, at least once; the slices are per
    /// joint, empty for a derivative not in `want`.
    pub fn visit_piece_ranges(
        &self,
        ta: f64,
        tb: f64,
        want: [bool; 3],
        mut f: impl FnMut(usize, PieceRanges<'_>),
    ) {
        let first = self
            .starts
            .partition_point(|s| s.hi() < ta)
            .saturating_sub(1);
        // per-joint scratch on the stack for up to `STACK_JOINTS` joints
        let mut stack = [[Interval::ZERO; STACK_JOINTS]; 3];
        let mut heap: [Vec<Interval>; 3] = Default::default();
        let mut emit = |i: usize, lo: f64, hi: f64, p: usize| {
            let rows = &self.polys[i];
            let joints = rows.len();
            let [bq, bqd, bqdd]: [&mut [Interval]; 3] = if joints <= STACK_JOINTS {
                let [a, b, c] = &mut stack;
                [&mut a[..joints], &mut b[..joints], &mut c[..joints]]
            } else {
                for h in heap.iter_mut() {
                    h.resize(joints, Interval::ZERO);
                }
                let [a, b, c] = &mut heap;
                [&mut a[..], &mut b[..], &mut c[..]]
            };
            let order = |k: usize, buf: &mut [Interval]| -> usize {
                if !want[k] {
                    return 0;
                }
                for (o, poly) in buf.iter_mut().zip(rows) {
                    *o = poly.derivative_range(k, lo, hi);
                }
                joints
            };
            let (nq, nqd, nqdd) = (order(0, bq), order(1, bqd), order(2, bqdd));
            f(
                p,
                PieceRanges {
                    q: &bq[..nq],
                    qd: &bqd[..nqd],
                    qdd: &bqdd[..nqdd],
                },
            );
        };
        let mut count = 0;
        for i in first..self.traj.pieces.len() {
            let p = &self.traj.pieces[i];
            let s = self.starts[i];
            if s.lo() > tb {
                break;
            }
            let d = p.duration;
            let piece_end = s + Interval::point(d);
            if ta > piece_end.hi() {
                continue;
            }
            let lo = (Interval::point(ta) - s).lo().max(0.0);
            let hi = (Interval::point(tb) - s).hi().min(d);
            if lo > hi {
                continue;
            }
            emit(i, lo, hi, count);
            count += 1;
        }
        if count == 0 {
            let last = self.traj.pieces.len() - 1;
            let d = self.traj.pieces[last].duration;
            emit(last, d, d, 0);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::fixtures::two_pieces;

    #[test]
    fn a_timeline_parses_every_row_once_and_names_a_malformed_one() {
        let t = Timeline::new(two_pieces()).unwrap();
        assert_eq!(t.polynomials(1)[0].coeffs(), [0.25, 1.0, 1.0]);
        assert_eq!(t.polynomials(0)[1].coeffs(), [1.0, -1.0]);
        assert!(t.start(1).contains(0.5) && t.end().contains(0.75));
        let cases = [
            (vec![vec![0.0], vec![]], "pieces[1].coeffs[1]"),
            (vec![vec![0.0], vec![f64::NAN]], "pieces[1].coeffs[1][0]"),
            (vec![vec![0.0; 9], vec![0.0]], "pieces[1].coeffs[0]"),
        ];
        for (rows, field) in cases {
            let mut traj = two_pieces();
            traj.pieces[1].coeffs = rows;
            let e = Timeline::new(traj).unwrap_err();
            assert_eq!(e.field(), field, "{e}");
        }
        let e = Timeline::new(Trajectory::new(vec![])).unwrap_err();
        assert_eq!(e.field(), "pieces");
    }
}
