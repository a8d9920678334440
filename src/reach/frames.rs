//! The robot's frames at one configuration as floats with rigorous radii
//! (midpoint–radius form): the forward kinematics `F_i(c)` that the
//! linearisation of [`super::cartesian`] evaluates at the centre `c` of a
//! joint box (paper eq. 6: the link points `F_k(c)x` and the joint axes
//! `z_{i−1}`, `o_{i−1}` there).
//!
//! Every entry is a float `m` and a radius `r` with the exact real value of
//! the standard DH chain `A_1(c_1) ⋯ A_i(c_i)` inside `[m − r, m + r]`. The
//! midpoints are computed in round-to-nearest, exactly the products and sums
//! of the interval kinematics (`robot::kinematics`, `compose_dh`); each entry's
//! radius is the propagated radius of its inputs plus the rounding of its own
//! expression, evaluated as a float sum and widened once (see
//! [`FrameMidRad::compose`]). The sines and cosines come from the interval
//! sine/cosine of the enclosure of `θ = c + offset`, so their error is
//! enclosed like everything else. Beside the interval kinematics this needs
//! about a third of the instructions (no outward rounding per operation) and
//! is as tight (tested against it).

// Index loops mirror the formulas (rows, columns, components).
#![allow(clippy::needless_range_loop)]

use crate::interval::{Interval, TINY, round_up};
#[cfg(test)]
use crate::robot::spatial::Transform;
use crate::robot::{Dh, RobotModel, Twist};

/// The relative widening of each entry's radius, `2⁻⁴⁹ = 16u`: the radius sum
/// of one entry has at most 5 roundings in a chain (its exact value is below
/// the float one times `1 + γ₅`, `γ₅ < 5.1u`), the midpoint's rounding is at
/// most `γ₃ < 3.1u` of the absolute terms, and the widening itself loses at
/// most `u` — so `16u` covers both with room to spare. (A larger factor only
/// loosens: over the six frames of the PUMA each `u` of it adds about
/// `5·10⁻¹⁵` to the last frame's radii.)
const WIDEN: f64 = 1.7763568394002505e-15;

/// A real number known to lie in `m ± r`.
#[derive(Clone, Copy, Debug)]
struct MidRad {
    m: f64,
    r: f64,
}

impl MidRad {
    fn of(x: Interval) -> Self {
        let (m, r) = x.mid_rad();
        MidRad { m, r }
    }
}

/// A sound radius from the float sums `rad` (the inputs' radii carried
/// through) and `abs` (the absolute values of the midpoint's terms, whose
/// rounding it bounds): `rad + (abs + rad)·2⁻⁴⁹ + 64·TINY`, rounded up (the
/// `TINY`s cover underflow, which these magnitudes never come near).
#[inline(always)]
fn widen(rad: f64, abs: f64) -> f64 {
    round_up(rad + (abs + rad) * WIDEN + 64.0 * TINY)
}

/// `c·u ± s·v` for `c ∈ c.m ± c.r`, `u ∈ um ± ur` (likewise `s`, `v`) in
/// midpoint–radius form: the midpoint `c.m·um ± s.m·vm` in round-to-nearest,
/// the radius `|c.m| ur + c.r (|um| + ur) + |s.m| vr + s.r (|vm| + vr)` (which
/// bounds `|c u − c.m um|` and its twin exactly) plus the rounding.
#[inline(always)]
fn lin2(
    c: MidRad,
    (um, ur): (f64, f64),
    s: MidRad,
    (vm, vr): (f64, f64),
    minus: bool,
) -> (f64, f64) {
    let (cu, sv) = (c.m * um, s.m * vm);
    let mid = if minus { cu - sv } else { cu + sv };
    let abs = cu.abs() + sv.abs();
    let rad = c.m.abs() * ur + c.r * (um.abs() + ur) + s.m.abs() * vr + s.r * (vm.abs() + vr);
    (mid, widen(rad, abs))
}

/// A joint axis in midpoint–radius form: `z ∈ ẑ ± r_z`, `o ∈ ô ± r_o`
/// componentwise.
#[derive(Clone, Copy, Debug)]
pub(super) struct AxisMidRad {
    pub(super) z: [f64; 3],
    pub(super) z_rad: [f64; 3],
    pub(super) o: [f64; 3],
    pub(super) o_rad: [f64; 3],
}

impl AxisMidRad {
    /// The first joint's axis: the base `z` through the base origin (exact).
    pub(super) const BASE: AxisMidRad = AxisMidRad {
        z: [0.0, 0.0, 1.0],
        z_rad: [0.0; 3],
        o: [0.0; 3],
        o_rad: [0.0; 3],
    };
}

/// A base → link frame in midpoint–radius form: `R ∈ R̂ ± R_r`,
/// `o ∈ ô ± o_r` componentwise (`rot[row][column]`).
#[derive(Clone, Copy, Debug)]
pub(super) struct FrameMidRad {
    rot: [[f64; 3]; 3],
    rot_rad: [[f64; 3]; 3],
    pos: [f64; 3],
    pos_rad: [f64; 3],
}

impl FrameMidRad {
    /// The base frame (exact).
    pub(super) const IDENTITY: FrameMidRad = FrameMidRad {
        rot: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        rot_rad: [[0.0; 3]; 3],
        pos: [0.0; 3],
        pos_rad: [0.0; 3],
    };

    /// A frame of the interval kinematics in midpoint–radius form (the test
    /// reference).
    #[cfg(test)]
    pub(super) fn from_intervals(f: &Transform<Interval>) -> Self {
        let mut m = FrameMidRad::IDENTITY;
        for c in 0..3 {
            for b in 0..3 {
                (m.rot[c][b], m.rot_rad[c][b]) = f.rot[c][b].mid_rad();
            }
            (m.pos[c], m.pos_rad[c]) = f.pos[c].mid_rad();
        }
        m
    }

    /// This frame as intervals (`m ± r`, outward).
    #[cfg(test)]
    pub(super) fn to_intervals(self) -> Transform<Interval> {
        let iv = |m: f64, r: f64| Interval::point(m).inflate(r);
        Transform {
            rot: std::array::from_fn(|c| {
                std::array::from_fn(|b| iv(self.rot[c][b], self.rot_rad[c][b]))
            }),
            pos: std::array::from_fn(|c| iv(self.pos[c], self.pos_rad[c])),
        }
    }

    /// The joint axis of this frame (its `z`) and its origin.
    pub(super) fn axis(&self) -> AxisMidRad {
        AxisMidRad {
            z: std::array::from_fn(|c| self.rot[c][2]),
            z_rad: std::array::from_fn(|c| self.rot_rad[c][2]),
            o: self.pos,
            o_rad: self.pos_rad,
        }
    }

    /// `F x` for a point `x` fixed in this frame, in midpoint–radius form:
    /// `p̂ = R̂x + ô` in round-to-nearest and
    /// `r_p = R_r|x| + o_r + 2⁻⁴⁹(|R̂||x| + |ô| + R_r|x| + o_r)`, one widening
    /// (`2⁻⁴⁹ = 16u ≥ 2γ₄` covers the four roundings of each float sum, the
    /// `TINY`s underflow). A frame origin (`x = 0`) is the position.
    pub(super) fn point(&self, x: [f64; 3]) -> ([f64; 3], [f64; 3]) {
        if x == [0.0; 3] {
            return (self.pos, self.pos_rad);
        }
        let mut p = [0.0; 3];
        let mut p_rad = [0.0; 3];
        for c in 0..3 {
            let mut centre = self.pos[c];
            let mut abs = self.pos[c].abs();
            let mut rad = self.pos_rad[c];
            for b in 0..3 {
                let m = self.rot[c][b] * x[b];
                centre += m;
                abs += m.abs();
                rad += self.rot_rad[c][b] * x[b].abs();
            }
            p[c] = centre;
            p_rad[c] = widen(rad, abs);
        }
        (p, p_rad)
    }

    /// `T ∘ A(θ)` for this frame `T` and link `dh` with `sin θ ∈ s`,
    /// `cos θ ∈ c`: the DH structure of `compose_dh` (`R Rz(θ)` mixes the
    /// first two columns, `Rx(α)` permutes — right-angle twists, exact — or
    /// mixes the new second and the third, the origin moves by
    /// `a·m₀ + d·r₂`), every entry by [`lin2`] or, for the origin,
    /// `ô + a m̂₀ + d r̂₂` with radius `o_r + |a| m₀,r + |d| r₂,r` widened once.
    fn compose(&self, dh: &Dh, s: MidRad, c: MidRad) -> FrameMidRad {
        let col = |k: usize| -> [(f64, f64); 3] {
            std::array::from_fn(|row| (self.rot[row][k], self.rot_rad[row][k]))
        };
        let (r0, r1, r2) = (col(0), col(1), col(2));
        let m0: [(f64, f64); 3] = std::array::from_fn(|k| lin2(c, r0[k], s, r1[k], false));
        let m1: [(f64, f64); 3] = std::array::from_fn(|k| lin2(c, r1[k], s, r0[k], true));
        let neg = |v: [(f64, f64); 3]| v.map(|(m, r)| (-m, r));
        let (n1, n2) = match dh.twist {
            Twist::Zero => (m1, r2),
            Twist::PlusQuarter => (r2, neg(m1)),
            Twist::MinusQuarter => (neg(r2), m1),
            Twist::Half => (neg(m1), neg(r2)),
            Twist::General => {
                let (sa, ca) = (MidRad::of(dh.sin_alpha), MidRad::of(dh.cos_alpha));
                (
                    std::array::from_fn(|k| lin2(ca, m1[k], sa, r2[k], false)),
                    std::array::from_fn(|k| lin2(ca, r2[k], sa, m1[k], true)),
                )
            }
        };
        let mut out = FrameMidRad::IDENTITY;
        for k in 0..3 {
            let (am, dm) = (dh.a * m0[k].0, dh.d * r2[k].0);
            out.pos[k] = self.pos[k] + am + dm;
            out.pos_rad[k] = widen(
                self.pos_rad[k] + dh.a.abs() * m0[k].1 + dh.d.abs() * r2[k].1,
                self.pos[k].abs() + am.abs() + dm.abs(),
            );
            for (b, v) in [m0[k], n1[k], n2[k]].into_iter().enumerate() {
                (out.rot[k][b], out.rot_rad[k][b]) = v;
            }
        }
        out
    }
}

/// Every base → link-`i` frame of `model` at the joint values `q` (rad, one
/// per joint) into `out` (`out[i]` is frame `i + 1`, as
/// `robot::forward_kinematics` numbers them).
pub(super) fn frames_at(model: &RobotModel, q: &[f64], out: &mut [FrameMidRad]) {
    debug_assert_eq!(q.len(), model.dof());
    let mut t = FrameMidRad::IDENTITY;
    for ((link, &qi), slot) in model.links.iter().zip(q).zip(out.iter_mut()) {
        let theta = if link.dh.offset == 0.0 {
            Interval::point(qi)
        } else {
            Interval::point(qi) + Interval::point(link.dh.offset)
        };
        let (s, c) = theta.sin_cos();
        t = t.compose(&link.dh, MidRad::of(s), MidRad::of(c));
        *slot = t;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::{Data, forward_kinematics};

    fn xorshift(seed: &mut u64) -> f64 {
        *seed ^= *seed << 13;
        *seed ^= *seed >> 7;
        *seed ^= *seed << 17;
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A PUMA with every twist made general (60°, −30°, …) and offsets, so
    /// that the `Twist::General` and offset paths are exercised too.
    fn general_arm() -> RobotModel {
        let text = crate::robot::PUMA560_TOML
            .replace("alpha_deg = 90.0", "alpha_deg = 61.0")
            .replace("alpha_deg = -90.0", "alpha_deg = -33.0")
            .replace("alpha_deg = 0.0", "alpha_deg = 17.0\noffset_deg = 12.5");
        RobotModel::from_toml_str(&text, "test").expect("a valid robot file")
    }

    /// The float frames contain the interval kinematics at the same point
    /// (both enclose the exact chain) and are within `1e-13` of its width, at
    /// random configurations of the PUMA and of an arm with general twists,
    /// including joint values far outside ±π.
    #[test]
    fn float_frames_enclose_the_interval_kinematics() {
        for model in [RobotModel::puma560(), general_arm()] {
            let n = model.dof();
            let mut data = Data::<Interval>::new(&model);
            let mut seed = 0x00fa_110f_u64;
            let mut frames = vec![FrameMidRad::IDENTITY; n];
            for round in 0..3000 {
                let span = [1.0, 7.0, 100.0][round % 3];
                let q: Vec<f64> = (0..n)
                    .map(|_| span * (2.0 * xorshift(&mut seed) - 1.0))
                    .collect();
                frames_at(&model, &q, &mut frames);
                let qi: Vec<Interval> = q.iter().map(|&x| Interval::point(x)).collect();
                let reference = forward_kinematics(&model, &mut data, &qi);
                for (i, (f, r)) in frames.iter().zip(reference).enumerate() {
                    let refm = FrameMidRad::from_intervals(r);
                    let got = f.to_intervals();
                    let check = |g: Interval, x: Interval, what: &str| {
                        assert!(
                            g.lo() <= x.lo() && x.hi() <= g.hi(),
                            "frame {i} {what}: float {g:?} misses interval {x:?} at {q:?}"
                        );
                        assert!(
                            g.rad() <= x.rad() + 1e-13,
                            "frame {i} {what}: {g:?} vs {x:?}"
                        );
                    };
                    for a in 0..3 {
                        for b in 0..3 {
                            check(got.rot[a][b], r.rot[a][b], "rotation");
                        }
                        check(got.pos[a], r.pos[a], "origin");
                    }
                    // the test reference's own midpoints agree to rounding
                    assert!((refm.pos[0] - f.pos[0]).abs() <= 1e-12);
                }
            }
        }
    }
}
