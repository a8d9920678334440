//! One joint's polynomial on one piece: `p(τ) = Σ_k c_k τ^k`, degree ≤ 7, in the
//! piece's local time `τ` (s), coefficients in ascending powers exactly as on
//! the wire (`coeffs[j] = [c0, c1, …]`, `docs/contract.md`).
//!
//! Two kinds of evaluation:
//! * **point values** in `f64` (Horner): position (rad), velocity (rad/s),
//!   acceleration (rad/s²), jerk (rad/s³) — for simulation and planning;
//! * **sound ranges** over a time interval `[τa, τb]`: an [`Interval`] that
//!   contains `{p⁽ᵏ⁾(τ) : τ ∈ [τa, τb]}` for the *exact real* polynomial, whatever
//!   the rounding. These are the desired-trajectory part of the reachable set,
//!   `q([t_j, t_j+1]) ⊆ q_des([t_j, t_j+1]) ⊕ (−E_q)` (`docs/maths.md` §1).
//!
//! # How the ranges are made sound
//!
//! The range of `p` over `[a, b]` is enclosed by its **Bernstein coefficients**
//! on that interval. Each step below encloses the exact real result of the
//! previous one; the implementation ([`bernstein`]) runs them in
//! midpoint–radius floats with a running error bound (every rounding adds
//! `u|result|` to a radius that also carries the inputs' radii), which is as
//! sound as outward-rounded interval arithmetic and cheaper (with the point
//! queries moved to Horner's rule, the Bernstein work of a 4-candidate
//! verification went from 0.82 to 0.44 M instructions) — the interval version
//! is kept as its test reference:
//!
//! 1. The derivative's coefficients `c_j · j!/(j−k)!`: the integer factors are
//!    exact; the product is enclosed by the one-ulp interval on the side given
//!    by its exact error (fused multiply-add), a point when it is exact.
//! 2. Taylor shift to `a`: the coefficients `e_k` of `p(a + x)` (repeated
//!    synthetic division by `x − a`).
//! 3. Scaling to `u ∈ [0, 1]`: `d_k = e_k h^k` with `h` an enclosure of
//!    the exact `b − a`. For every `h' ∈ h` (in particular the exact one) the
//!    exact coefficients of `p(a + h'u)` lie in the `d_k`.
//! 4. Bernstein coefficients `β_i = Σ_{k≤i} C(i,k)/C(n,k) · d_k` (division by
//!    the exact integer `C(n,k)`, then a Pascal triangle of additions).
//!    Because the Bernstein basis on `[0, 1]` is non-negative and sums to one, `p(a + h'u)` is a convex combination of the
//!    exact `β_i` for `u ∈ [0, 1]`, so the range lies in `[min β_i, max β_i]`.
//!
//! Each step encloses the exact real result of the previous one, so the final
//! interval contains the exact range. `β_0 = p(a)` and `β_n = p(b)`, so where
//! the polynomial is monotone on `[a, b]` the enclosure is the endpoint values
//! up to rounding; otherwise the excess is `O(h²)`. To tighten further, the
//! side (lower or upper bound) whose extreme Bernstein coefficient is an
//! interior one is refined by branch and bound: the subinterval holding the
//! current bound is bisected until the bound comes from an end coefficient
//! (a point value) or the budget is spent. The leaves always cover `[a, b]`
//! and each bound is sound, so the minimum over the leaves is sound.
//! For intervals of 1–4 ms on typical motions the width is the true width plus
//! a few ulps (far below 1e-9).

use crate::interval::{Interval, TINY, round_down, round_up};

use super::error::TrajectoryError;

/// Highest polynomial degree accepted (the wire contract allows ≤ 7).
pub const MAX_DEGREE: usize = 7;
/// Largest number of coefficients of one polynomial (`MAX_DEGREE + 1`).
pub const MAX_COEFFS: usize = MAX_DEGREE + 1;
/// Tightening effort of a range query: at most this many bisections per side
/// (lower / upper bound), spent only where an interior extreme makes the plain
/// Bernstein enclosure loose (none where the polynomial is monotone).
pub const REFINEMENT_BUDGET: usize = 24;

/// `BINOM[n][k] = C(n, k)` for `n, k ≤ 7` (exact in `f64`).
const BINOM: [[f64; MAX_COEFFS]; MAX_COEFFS] = binomials();

/// `FALLING[j][k] = j!/(j−k)!` for `k ≤ j ≤ 7` (0 above the diagonal; exact in `f64`).
const FALLING: [[f64; MAX_COEFFS]; MAX_COEFFS] = falling_factorials();

const fn binomials() -> [[f64; MAX_COEFFS]; MAX_COEFFS] {
    let mut b = [[0.0; MAX_COEFFS]; MAX_COEFFS];
    let mut n = 0;
    while n < MAX_COEFFS {
        b[n][0] = 1.0;
        let mut k = 1;
        while k <= n {
            b[n][k] = b[n - 1][k - 1] + if k < n { b[n - 1][k] } else { 0.0 };
            k += 1;
        }
        n += 1;
    }
    b
}

const fn falling_factorials() -> [[f64; MAX_COEFFS]; MAX_COEFFS] {
    let mut f = [[0.0; MAX_COEFFS]; MAX_COEFFS];
    let mut j = 0;
    while j < MAX_COEFFS {
        f[j][0] = 1.0;
        let mut k = 1;
        while k <= j {
            f[j][k] = f[j][k - 1] * (j + 1 - k) as f64;
            k += 1;
        }
        j += 1;
    }
    f
}

/// A polynomial of degree ≤ 7 with finite `f64` coefficients in ascending powers
/// of the local time `τ` (s). Position coefficients are in rad/s^k.
///
/// Trailing zero coefficients are dropped on construction (the zero polynomial
/// keeps one coefficient), so [`Polynomial::coeffs`] has `degree() + 1` entries.
#[derive(Clone, Copy, PartialEq)]
pub struct Polynomial {
    c: [f64; MAX_COEFFS],
    len: usize,
}

impl std::fmt::Debug for Polynomial {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_tuple("Polynomial").field(&self.coeffs()).finish()
    }
}

impl Default for Polynomial {
    fn default() -> Self {
        Polynomial::zero()
    }
}

impl Polynomial {
    /// The polynomial with coefficients `coeffs` (ascending powers). Errors
    /// (field `coeffs` or `coeffs[k]`): no coefficient, more than eight, a
    /// non-finite coefficient.
    pub fn new(coeffs: &[f64]) -> Result<Self, TrajectoryError> {
        if coeffs.is_empty() {
            return Err(TrajectoryError::EmptyPolynomial {
                field: "coeffs".into(),
            });
        }
        if coeffs.len() > MAX_COEFFS {
            return Err(TrajectoryError::DegreeTooHigh {
                field: "coeffs".into(),
                found: coeffs.len(),
            });
        }
        for (k, &v) in coeffs.iter().enumerate() {
            if !v.is_finite() {
                return Err(TrajectoryError::NonFinite {
                    field: format!("coeffs[{k}]"),
                    value: v,
                });
            }
        }
        let mut c = [0.0; MAX_COEFFS];
        c[..coeffs.len()].copy_from_slice(coeffs);
        Ok(Self::from_array(c))
    }

    /// Like [`Polynomial::new`], but `None` instead of an error (for rows of an
    /// unvalidated piece).
    pub(crate) fn try_from_row(coeffs: &[f64]) -> Option<Self> {
        if coeffs.is_empty() || coeffs.len() > MAX_COEFFS || coeffs.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut c = [0.0; MAX_COEFFS];
        c[..coeffs.len()].copy_from_slice(coeffs);
        Some(Self::from_array(c))
    }

    /// From a full array of eight coefficients; the caller guarantees finiteness.
    fn from_array(c: [f64; MAX_COEFFS]) -> Self {
        debug_assert!(c.iter().all(|v| v.is_finite()));
        let mut len = MAX_COEFFS;
        while len > 1 && c[len - 1] == 0.0 {
            len -= 1;
        }
        // Normalise the dropped tail (and `-0.0`) so that equality is structural.
        let mut c = c;
        for v in &mut c[len..] {
            *v = 0.0;
        }
        Polynomial { c, len }
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Polynomial {
            c: [0.0; MAX_COEFFS],
            len: 1,
        }
    }

    /// The constant polynomial `c0` (rad). Errors when `c0` is not finite.
    pub fn constant(c0: f64) -> Result<Self, TrajectoryError> {
        Self::new(&[c0])
    }

    /// The coefficients in ascending powers, `degree() + 1` of them.
    pub fn coeffs(&self) -> &[f64] {
        &self.c[..self.len]
    }

    /// The degree (0 for constants, including the zero polynomial).
    pub fn degree(&self) -> usize {
        self.len - 1
    }

    /// Whether the polynomial is constant (degree 0): zero velocity and acceleration.
    pub fn is_constant(&self) -> bool {
        self.len == 1
    }

    /// The value `p(τ)` at local time `τ` (s), by Horner's scheme in `f64`.
    pub fn eval(&self, tau: f64) -> f64 {
        self.coeffs()
            .iter()
            .rev()
            .fold(0.0, |acc, &c| acc * tau + c)
    }

    /// The `order`-th time derivative at `τ` (s): order 0 position (rad),
    /// 1 velocity (rad/s), 2 acceleration (rad/s²), 3 jerk (rad/s³), … .
    pub fn eval_derivative(&self, order: usize, tau: f64) -> f64 {
        if order >= self.len {
            return 0.0;
        }
        let mut acc = 0.0;
        for j in (order..self.len).rev() {
            acc = acc * tau + self.c[j] * FALLING[j][order];
        }
        acc
    }

    /// Velocity `p'(τ)` (rad/s).
    pub fn velocity(&self, tau: f64) -> f64 {
        self.eval_derivative(1, tau)
    }

    /// Acceleration `p''(τ)` (rad/s²).
    pub fn acceleration(&self, tau: f64) -> f64 {
        self.eval_derivative(2, tau)
    }

    /// Jerk `p'''(τ)` (rad/s³).
    pub fn jerk(&self, tau: f64) -> f64 {
        self.eval_derivative(3, tau)
    }

    /// The derivative polynomial, coefficients rounded to nearest `f64` (for
    /// point evaluation; the sound ranges never use it). Returns an error only
    /// if a coefficient overflows.
    pub fn derivative(&self) -> Result<Polynomial, TrajectoryError> {
        let mut c = [0.0; MAX_COEFFS];
        for j in 1..self.len {
            c[j - 1] = self.c[j] * j as f64;
        }
        Self::checked(c)
    }

    /// The polynomial `x ↦ p(τ0 + x)` (Taylor shift by `τ0` s), coefficients
    /// rounded to nearest (a trajectory definition, not a bound).
    pub fn shifted(&self, tau0: f64) -> Result<Polynomial, TrajectoryError> {
        let mut c = self.c;
        let n = self.len;
        for k in 0..n.saturating_sub(1) {
            for j in (k..n - 1).rev() {
                c[j] += tau0 * c[j + 1];
            }
        }
        Self::checked(c)
    }

    /// The polynomial `x ↦ p(σ x)`: the same values traversed at speed `σ`
    /// (coefficients `c_k σ^k`, rounded to nearest).
    pub fn time_scaled(&self, sigma: f64) -> Result<Polynomial, TrajectoryError> {
        let mut c = self.c;
        let mut s = 1.0;
        for v in c.iter_mut().take(self.len) {
            *v *= s;
            s *= sigma;
        }
        Self::checked(c)
    }

    fn checked(c: [f64; MAX_COEFFS]) -> Result<Polynomial, TrajectoryError> {
        for (k, &v) in c.iter().enumerate() {
            if !v.is_finite() {
                return Err(TrajectoryError::NonFinite {
                    field: format!("coeffs[{k}]"),
                    value: v,
                });
            }
        }
        Ok(Self::from_array(c))
    }

    /// The interval coefficients of the `order`-th derivative (each encloses the
    /// exact `c_j · j!/(j−order)!`); returns how many there are (≥ 1).
    fn derivative_coeffs(&self, order: usize, out: &mut [Interval; MAX_COEFFS]) -> usize {
        if order >= self.len {
            out[0] = Interval::ZERO;
            return 1;
        }
        for j in order..self.len {
            let f = FALLING[j][order];
            out[j - order] = product_enclosure(self.c[j], f);
        }
        self.len - order
    }

    /// A sound enclosure of the range of the `order`-th derivative over the
    /// local time interval between `ta` and `tb` (s, either order): contains
    /// `p⁽ᵒʳᵈᵉʳ⁾(τ)` of the exact real polynomial for every real `τ` in it.
    /// Non-finite arguments give [`Interval::ENTIRE`]. See the module docs.
    pub fn derivative_range(&self, order: usize, ta: f64, tb: f64) -> Interval {
        let mut d = [Interval::ZERO; MAX_COEFFS];
        let n = self.derivative_coeffs(order, &mut d);
        if n == 1 {
            return d[0];
        }
        if !(ta.is_finite() && tb.is_finite()) {
            return Interval::ENTIRE;
        }
        let (a, b) = if ta <= tb { (ta, tb) } else { (tb, ta) };
        if a == b {
            return horner(&d[..n], a);
        }
        enclose(&d[..n], a, b)
    }

    /// Sound range of the position (rad) over `[ta, tb]` (s).
    pub fn position_range(&self, ta: f64, tb: f64) -> Interval {
        self.derivative_range(0, ta, tb)
    }

    /// Sound range of the velocity (rad/s) over `[ta, tb]` (s).
    pub fn velocity_range(&self, ta: f64, tb: f64) -> Interval {
        self.derivative_range(1, ta, tb)
    }

    /// Sound range of the acceleration (rad/s²) over `[ta, tb]` (s).
    pub fn acceleration_range(&self, ta: f64, tb: f64) -> Interval {
        self.derivative_range(2, ta, tb)
    }

    /// Sound range of the jerk (rad/s³) over `[ta, tb]` (s).
    pub fn jerk_range(&self, ta: f64, tb: f64) -> Interval {
        self.derivative_range(3, ta, tb)
    }

    /// Evaluation at an interval time argument `t` (s): an enclosure of
    /// `{p(τ) : τ ∈ t}` for the exact polynomial (for a point interval, a
    /// rigorous enclosure of the exact value). Unbounded `t` gives
    /// [`Interval::ENTIRE`] unless `p` is constant.
    pub fn eval_interval(&self, t: Interval) -> Interval {
        self.derivative_range(0, t.lo(), t.hi())
    }

    /// The `order`-th derivative at an interval time argument `t` (s); see
    /// [`Polynomial::eval_interval`].
    pub fn eval_derivative_interval(&self, order: usize, t: Interval) -> Interval {
        self.derivative_range(order, t.lo(), t.hi())
    }
}

/// The tightest interval holding the exact real product `c · f` of two finite
/// numbers: the rounded product `r` and its exact error `c·f − r` (by a fused
/// multiply-add, which rounds once) tell on which side of `r` the exact value
/// lies; an exact product is a point.
fn product_enclosure(c: f64, f: f64) -> Interval {
    if c == 0.0 || f == 1.0 {
        return Interval::point(c * f);
    }
    let r = c * f;
    // Near the subnormal range the error term itself may round to zero; there
    // (and on overflow) use the outward-rounded interval product.
    if !r.is_finite() || r.abs() < 1e-290 {
        return Interval::point(c) * Interval::point(f);
    }
    let err = c.mul_add(f, -r);
    if err == 0.0 {
        Interval::point(r)
    } else if err > 0.0 {
        Interval::hull_of(r, r.next_up())
    } else {
        Interval::hull_of(r.next_down(), r)
    }
}

/// `x · i` for a point `x`, rounded outward: two products instead of the four
/// of a general interval product (the exact range of `x·y` over `y ∈ i` has its
/// ends at `x·lo` and `x·hi`).
#[inline]
fn mul_point(x: f64, i: Interval) -> Interval {
    let (p, q) = (x * i.lo(), x * i.hi());
    let (lo, hi) = if p <= q { (p, q) } else { (q, p) };
    if lo.is_nan() || hi.is_nan() {
        // 0 · inf: leave it to the general product.
        return Interval::point(x) * i;
    }
    Interval::new(round_down(lo), round_up(hi)).unwrap_or(Interval::ENTIRE)
}

/// `i / c` for a point `c > 0`, rounded outward (dividing by a positive
/// number keeps the order of the ends).
#[cfg(test)]
fn div_positive(i: Interval, c: f64) -> Interval {
    debug_assert!(c > 0.0);
    Interval::new(round_down(i.lo() / c), round_up(i.hi() / c)).unwrap_or(Interval::ENTIRE)
}

/// The value at the point `a` (finite) of the polynomial with interval
/// coefficients `p` (ascending powers), by Horner's rule in outward-rounded
/// interval arithmetic: an enclosure of the exact value, `n` operations
/// instead of the enclosure's `O(n²)`. These are the very operations of the
/// first pass of the interval Taylor shift ([`bernstein_intervals`]), whose
/// `β_0` is this value (tested bit for bit).
fn horner(p: &[Interval], a: f64) -> Interval {
    let n = p.len() - 1;
    if a == 0.0 {
        return p[0];
    }
    let mut acc = p[n];
    for &c in p[..n].iter().rev() {
        acc = c + mul_point(a, acc);
    }
    acc
}

/// The Bernstein enclosure of a polynomial over one interval.
#[derive(Clone, Copy)]
struct Bernstein {
    /// `[min β_i, max β_i]`: contains the exact range.
    range: Interval,
    /// Whether the lower bound comes from an end coefficient (`β_0` or `β_n`).
    lo_at_end: bool,
    /// Whether the upper bound comes from an end coefficient.
    hi_at_end: bool,
    /// `β_0`, enclosing the value at the left end.
    first: Interval,
    /// `β_n`, enclosing the value at the right end.
    last: Interval,
}

/// The Bernstein enclosure of the polynomial with interval coefficients `p`
/// (ascending powers, `p.len() ≥ 2`) over `[a, b]` (finite, `a ≤ b`).
///
/// The steps of the module docs in midpoint–radius arithmetic on floats:
/// every value is a midpoint `m`, computed in round-to-nearest exactly as the
/// float algorithm would, and a radius `ρ` with the exact real value of the
/// step inside `m ± ρ`. Radii add under sums, become
/// `|m_x| ρ_y + ρ_x |m_y| + ρ_x ρ_y` under products (`|a| ρ` for the exact
/// shift `a`), start as the coefficients' radii and `ρ_h = u|ĥ|` for
/// `ĥ = fl(b − a)` (`u = 2⁻⁵³`), and every rounding adds `u|z|` for its
/// result `z` (round-to-nearest is within `u|z|` of the exact operation) —
/// the running error bound of Higham, *Accuracy and Stability*, §3.3, so a
/// step that happens to be exact costs no more than the interval version's
/// one ulp. The radii themselves are float sums; their own rounding (at most
/// `4·(3n + 2) ≤ 92` in a chain for `n ≤ 7`) is covered by one widening
/// `ρ (1 + 2⁻⁴⁴)` at the end, and underflow by `64·TINY`. No branch per
/// operation, unlike the interval version ([`bernstein_intervals`], the test
/// reference), and as tight to rounding.
fn bernstein(p: &[Interval], a: f64, b: f64) -> Bernstein {
    const U: f64 = f64::EPSILON / 2.0;
    let n = p.len() - 1;
    let mut m = [0.0; MAX_COEFFS];
    let mut r = [0.0; MAX_COEFFS];
    for (k, c) in p.iter().enumerate() {
        (m[k], r[k]) = c.mid_rad();
    }
    // Taylor shift: the coefficients of p(a + x); `a` is exact
    if a != 0.0 {
        let aa = a.abs();
        for k in 0..n {
            for j in (k..n).rev() {
                let t = a * m[j + 1];
                let s = m[j] + t;
                r[j] += aa * r[j + 1] + U * (t.abs() + s.abs());
                m[j] = s;
            }
        }
    }
    // scale to u ∈ [0, 1] by h^k and divide by C(n, k) (exact integers)
    let h = b - a;
    let (ha, hr) = (h.abs(), U * h.abs());
    let (mut hk, mut hk_r) = (1.0_f64, 0.0);
    for k in 1..=n {
        // h^k = h^(k−1) · h
        let next = hk * h;
        hk_r = hk.abs() * hr + hk_r * (ha + hr) + U * next.abs();
        hk = next;
        let prod = m[k] * hk;
        r[k] = m[k].abs() * hk_r + r[k] * (hk.abs() + hk_r) + U * prod.abs();
        m[k] = prod;
        let binom = BINOM[n][k];
        if binom != 1.0 {
            m[k] /= binom;
            r[k] = r[k] / binom + U * m[k].abs();
        }
    }
    // β_i = Σ_{k ≤ i} C(i, k) e_k by a Pascal triangle of additions
    for j in 1..=n {
        for i in (j..=n).rev() {
            let s = m[i] + m[i - 1];
            r[i] += r[i - 1] + U * s.abs();
            m[i] = s;
        }
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut ends = [(0.0, 0.0); 2];
    for i in 0..=n {
        let rad = round_up(r[i] + r[i] * BERNSTEIN_ERR + 64.0 * TINY);
        let (l, u) = (round_down(m[i] - rad), round_up(m[i] + rad));
        // a NaN or an infinity anywhere: nothing is known
        if !(l.is_finite() && u.is_finite()) {
            return Bernstein::unknown();
        }
        lo = lo.min(l);
        hi = hi.max(u);
        if i == 0 {
            ends[0] = (l, u);
        }
        if i == n {
            ends[1] = (l, u);
        }
    }
    let [first, last] = ends.map(|(l, u)| Interval::raw(l, u));
    Bernstein {
        range: Interval::raw(lo, hi),
        lo_at_end: first.lo() == lo || last.lo() == lo,
        hi_at_end: first.hi() == hi || last.hi() == hi,
        first,
        last,
    }
}

/// The relative widening of [`bernstein`]'s radii, `2⁻⁴⁴` (their own
/// rounding is below `γ₉₂ < 2⁻⁴⁵`).
const BERNSTEIN_ERR: f64 = 5.684341886080802e-14;

/// [`bernstein`] with an outward-rounded interval operation per step (the
/// reference the float version is tested against).
#[cfg(test)]
fn bernstein_intervals(p: &[Interval], a: f64, b: f64) -> Bernstein {
    let n = p.len() - 1;
    let mut e = [Interval::ZERO; MAX_COEFFS];
    e[..=n].copy_from_slice(p);
    // Taylor shift: e becomes the coefficients of p(a + x).
    let ai = Interval::point(a);
    if a != 0.0 {
        for k in 0..n {
            for j in (k..n).rev() {
                e[j] += mul_point(a, e[j + 1]);
            }
        }
    }
    // Scale to u ∈ [0, 1] with h ∋ b − a, and divide by C(n, k).
    let h = Interval::point(b) - ai;
    let mut hk = Interval::ONE;
    for k in 1..=n {
        hk *= h;
        e[k] *= hk;
        let binom = BINOM[n][k];
        if binom != 1.0 {
            e[k] = div_positive(e[k], binom);
        }
    }
    // β_i = Σ_{k ≤ i} C(i, k) e_k by a Pascal triangle of additions.
    for j in 1..=n {
        for i in (j..=n).rev() {
            let prev = e[i - 1];
            e[i] += prev;
        }
    }
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in &e[..=n] {
        lo = lo.min(v.lo());
        hi = hi.max(v.hi());
    }
    let lo_at_end = e[0].lo() == lo || e[n].lo() == lo;
    let hi_at_end = e[0].hi() == hi || e[n].hi() == hi;
    // lo ≤ hi and neither NaN: every e[i] is a valid interval.
    Bernstein {
        range: Interval::new(lo, hi).unwrap_or(Interval::ENTIRE),
        lo_at_end,
        hi_at_end,
        first: e[0],
        last: e[n],
    }
}

impl Bernstein {
    /// Nothing known (a non-finite coefficient): the whole line, with no end
    /// to refine from.
    fn unknown() -> Self {
        Bernstein {
            range: Interval::ENTIRE,
            lo_at_end: true,
            hi_at_end: true,
            first: Interval::ENTIRE,
            last: Interval::ENTIRE,
        }
    }
}

/// Bernstein enclosure over `[a, b]`, tightened where an interior Bernstein
/// coefficient is the extreme one (see [`refine`]).
fn enclose(p: &[Interval], a: f64, b: f64) -> Interval {
    let whole = bernstein(p, a, b);
    let range = whole.range;
    if (whole.lo_at_end && whole.hi_at_end) || !range.is_bounded() {
        return range;
    }
    let lo = if whole.lo_at_end {
        range.lo()
    } else {
        refine(p, a, b, &whole, false)
    };
    let hi = if whole.hi_at_end {
        range.hi()
    } else {
        -refine(p, a, b, &whole, true)
    };
    Interval::new(lo.max(range.lo()), hi.min(range.hi())).unwrap_or(range)
}

/// One side of a leaf for [`refine`], as a lower-bound problem (the upper side
/// is the lower side of `−p`): `(outer, at_end, inner, noise)` — a sound lower
/// bound, whether it comes from an end coefficient, an upper bound of the
/// value at an end of the leaf (so of the minimum), and the rounding noise
/// (width of the end coefficients).
fn side(e: &Bernstein, upper: bool) -> (f64, bool, f64, f64) {
    let noise = e.first.width().max(e.last.width());
    if upper {
        (
            -e.range.hi(),
            e.hi_at_end,
            -(e.first.lo().max(e.last.lo())),
            noise,
        )
    } else {
        (
            e.range.lo(),
            e.lo_at_end,
            e.first.hi().min(e.last.hi()),
            noise,
        )
    }
}

/// Branch and bound on one side of the range: a sound lower bound of `p` over
/// `[a, b]` (of `−p` when `upper`; the caller negates), starting from the
/// enclosure `whole` of the whole interval.
///
/// The leaves always partition `[a, b]` and each carries a sound lower bound
/// from its own Bernstein enclosure, so their minimum is a sound lower bound
/// of the range. The leaf holding the minimum is bisected until that minimum
/// comes from an end coefficient (it is then a point value up to rounding),
/// is within a few rounding widths of the best point value seen, or
/// [`REFINEMENT_BUDGET`] bisections are spent.
fn refine(p: &[Interval], a: f64, b: f64, whole: &Bernstein, upper: bool) -> f64 {
    const BUDGET: usize = REFINEMENT_BUDGET;
    let (outer0, _, mut inner, noise0) = side(whole, upper);
    let mut noise = noise0;
    // (a, b, lower bound, whether that bound is attained at an end coefficient)
    let mut leaves = [(0.0, 0.0, 0.0, false); BUDGET + 1];
    leaves[0] = (a, b, outer0, false);
    let mut n = 1;
    while n <= BUDGET {
        let (k, &(x, y, outer, at_end)) = leaves[..n]
            .iter()
            .enumerate()
            .min_by(|u, v| u.1.2.total_cmp(&v.1.2))
            .expect("at least one leaf");
        let m = 0.5 * x + 0.5 * y;
        if at_end || inner - outer <= 4.0 * noise || !(x < m && m < y) {
            break;
        }
        let (l1, e1, i1, n1) = side(&bernstein(p, x, m), upper);
        let (l2, e2, i2, n2) = side(&bernstein(p, m, y), upper);
        inner = inner.min(i1).min(i2);
        noise = noise.max(n1).max(n2);
        leaves[k] = (x, m, l1, e1);
        leaves[n] = (m, y, l2, e2);
        n += 1;
    }
    leaves[..n]
        .iter()
        .map(|l| l.2)
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(c: &[f64]) -> Polynomial {
        Polynomial::new(c).unwrap()
    }

    /// Uniform numbers in `[0, 1)` from a xorshift generator seeded `seed`.
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn tables_are_exact() {
        assert_eq!(BINOM[7], [1.0, 7.0, 21.0, 35.0, 35.0, 21.0, 7.0, 1.0]);
        assert_eq!(BINOM[4][2], 6.0);
        assert_eq!(FALLING[7][3], 210.0);
        assert_eq!(FALLING[5][5], 120.0);
        assert_eq!(FALLING[2][0], 1.0);
    }

    #[test]
    fn construction_errors_name_the_field() {
        assert!(matches!(
            Polynomial::new(&[]),
            Err(TrajectoryError::EmptyPolynomial { .. })
        ));
        let e = Polynomial::new(&[0.0; 9]).unwrap_err();
        assert!(matches!(e, TrajectoryError::DegreeTooHigh { found: 9, .. }));
        let e = Polynomial::new(&[0.0, 1.0, f64::NAN]).unwrap_err();
        assert_eq!(e.field(), "coeffs[2]");
        assert!(Polynomial::new(&[1.0; 8]).is_ok());
    }

    #[test]
    fn trailing_zeros_are_trimmed() {
        let p = poly(&[1.0, 2.0, 0.0, -0.0]);
        assert_eq!(p.coeffs(), &[1.0, 2.0]);
        assert_eq!(p.degree(), 1);
        assert_eq!(poly(&[0.0, 0.0]).coeffs(), &[0.0]);
        assert!(poly(&[3.0, 0.0]).is_constant());
    }

    #[test]
    fn evaluation_and_derivatives() {
        // p = 1 + 2τ + 3τ² + 4τ³
        let p = poly(&[1.0, 2.0, 3.0, 4.0]);
        let t = 0.5;
        assert_eq!(p.eval(t), 1.0 + 1.0 + 0.75 + 0.5);
        assert_eq!(p.velocity(t), 2.0 + 3.0 + 3.0);
        assert_eq!(p.acceleration(t), 6.0 + 12.0);
        assert_eq!(p.jerk(t), 24.0);
        assert_eq!(p.eval_derivative(4, t), 0.0);
        let d = p.derivative().unwrap();
        assert_eq!(d.coeffs(), &[2.0, 6.0, 12.0]);
    }

    #[test]
    fn shift_and_scale() {
        let p = poly(&[1.0, -2.0, 0.5, 0.25, -0.125]);
        let s = p.shifted(0.3).unwrap();
        let k = p.time_scaled(0.5).unwrap();
        for i in 0..=10 {
            let x = i as f64 * 0.1;
            assert!((s.eval(x) - p.eval(0.3 + x)).abs() < 1e-14);
            assert!((k.eval(x) - p.eval(0.5 * x)).abs() < 1e-14);
        }
    }

    #[test]
    fn range_of_a_parabola_is_exact_up_to_rounding() {
        // p = (τ − 1)² on [0, 3]: range [0, 4]; vertex inside, so bisection works.
        let p = poly(&[1.0, -2.0, 1.0]);
        let r = p.position_range(0.0, 3.0);
        assert!(r.contains(0.0) && r.contains(4.0), "{r:?}");
        assert!(r.lo() > -1e-12 && r.hi() < 4.0 + 1e-12, "{r:?}");
        // Monotone part: exact endpoints up to a few ulps.
        let r = p.position_range(1.5, 2.0);
        assert!(r.lo() <= 0.25 && r.lo() > 0.25 - 1e-14, "{r:?}");
        assert!(r.hi() >= 1.0 && r.hi() < 1.0 + 1e-14, "{r:?}");
        // Velocity 2τ − 2 and constant acceleration 2.
        let v = p.velocity_range(0.0, 3.0);
        assert!(v.contains(-2.0) && v.contains(4.0) && v.width() < 6.0 + 1e-12);
        assert_eq!(p.acceleration_range(0.0, 3.0), Interval::point(2.0));
        assert_eq!(p.jerk_range(0.0, 3.0), Interval::ZERO);
    }

    #[test]
    fn range_encloses_a_value_that_rounds_badly() {
        // 0.1 is not representable; the point range at τ = 0.1 must still
        // contain the exact value of the real polynomial at the f64 0.1.
        let p = poly(&[0.0, 0.0, 0.0, 3.0]);
        let r = p.eval_interval(Interval::point(0.1));
        let t = 0.1f64;
        assert!(r.contains(3.0 * t * t * t));
        assert!(r.width() < 1e-15);
    }

    /// A point query by Horner's rule is exactly the value coefficient `β_0`
    /// of the Bernstein enclosure over the same degenerate interval (the same
    /// operations), so it is as sound as that and never wider than its range;
    /// and it agrees with the float evaluation to within its rounding.
    #[test]
    fn point_ranges_by_horner_are_the_bernstein_value() {
        let mut next = uniform(0x9e37_79b9_7f4a_7c15_u64);
        for case in 0..2000 {
            let len = 1 + case % MAX_COEFFS;
            let c: Vec<f64> = (0..len).map(|_| 20.0 * next() - 10.0).collect();
            let p = poly(&c);
            let t = if case % 7 == 0 {
                0.0
            } else {
                3.0 * next() - 1.0
            };
            for order in 0..4 {
                let mut d = [Interval::ZERO; MAX_COEFFS];
                let n = p.derivative_coeffs(order, &mut d);
                let got = p.derivative_range(order, t, t);
                if n == 1 {
                    assert_eq!(got, d[0]);
                    continue;
                }
                let b = bernstein_intervals(&d[..n], t, t);
                assert_eq!(got, b.first, "case {case} order {order} t {t}");
                assert!(b.range.lo() <= got.lo() && got.hi() <= b.range.hi());
                let f = p.eval_derivative(order, t);
                assert!(got.contains(f) || (got.mid() - f).abs() <= 1e-12 * (1.0 + f.abs()));
                assert!(got.width() <= 1e-12 * (1.0 + f.abs()), "{got:?}");
            }
        }
    }

    /// `p(τ)` for float coefficients and `τ` in double-double (Horner with
    /// error-free products and sums): within `1e-28` of the magnitude of the
    /// terms, far below an ulp of the result.
    fn dd_value(c: &[f64], t: f64) -> (f64, f64) {
        let two_sum = |a: f64, b: f64| {
            let s = a + b;
            let bb = s - a;
            (s, (a - (s - bb)) + (b - bb))
        };
        let (mut hi, mut lo) = (c[c.len() - 1], 0.0);
        for &ck in c[..c.len() - 1].iter().rev() {
            // (hi + lo)·t, error-free in the leading product
            let p = hi * t;
            let e = hi.mul_add(t, -p);
            let (s1, e1) = two_sum(p, ck);
            let tail = e + lo * t + e1;
            (hi, lo) = two_sum(s1, tail);
        }
        (hi, lo)
    }

    /// The float Bernstein enclosure is sound against exact values and as
    /// tight as the outward-rounded interval evaluation of the same algorithm:
    /// its range contains `p(τ)` (double-double) at the ends and inside the
    /// window for coefficients at the corners of their intervals (its first
    /// and last coefficients the values at the ends), and its bounds are
    /// within `1e-12` of the interval version's. Random polynomials of every
    /// degree, coefficient scales `1e-3 … 1e3`, windows `1e-9 … 2` s at local
    /// times up to 60 s.
    #[test]
    fn float_bernstein_is_sound_and_as_tight_as_intervals() {
        let mut next = uniform(0x5eed_1234_abcd_ef01_u64);
        for case in 0..20_000 {
            let len = 2 + case % (MAX_COEFFS - 1);
            let scale = 10f64.powf(6.0 * next() - 3.0);
            let p: Vec<Interval> = (0..len)
                .map(|k| {
                    let c = scale * (2.0 * next() - 1.0);
                    if k % 3 == 1 {
                        Interval::point(c).inflate(1e-12 * c.abs())
                    } else {
                        Interval::point(c)
                    }
                })
                .collect();
            let a = if case % 5 == 0 {
                0.0
            } else {
                60.0 * next() - 1.0
            };
            let b = a + 10f64.powf(-9.0 + 9.3 * next());
            let (f, i) = (bernstein(&p, a, b), bernstein_intervals(&p, a, b));
            let size = i.range.mag().max(1.0);
            for (x, y) in [(f.range.lo(), i.range.lo()), (f.range.hi(), i.range.hi())] {
                assert!(
                    (x - y).abs() <= 1e-12 * size,
                    "case {case}: float {:?} vs interval {:?}",
                    f.range,
                    i.range
                );
            }
            for sample in 0..8 {
                let t = match sample {
                    0 => a,
                    1 => b,
                    _ => (a + next() * (b - a)).clamp(a, b),
                };
                let c: Vec<f64> = p
                    .iter()
                    .map(|x| if next() < 0.5 { x.lo() } else { x.hi() })
                    .collect();
                let (vh, vl) = dd_value(&c, t);
                let inside = |iv: Interval| iv.lo() - vh <= vl && vl <= iv.hi() - vh;
                assert!(
                    inside(f.range),
                    "case {case}: p({t}) = {vh} + {vl} outside {:?}",
                    f.range
                );
                if t == a {
                    assert!(
                        inside(f.first),
                        "case {case}: p(a) = {vh} outside {:?}",
                        f.first
                    );
                }
                if t == b {
                    assert!(
                        inside(f.last),
                        "case {case}: p(b) = {vh} outside {:?}",
                        f.last
                    );
                }
            }
        }
    }

    #[test]
    fn reversed_and_non_finite_arguments() {
        let p = poly(&[0.0, 1.0]);
        assert_eq!(p.position_range(2.0, 1.0), p.position_range(1.0, 2.0));
        assert_eq!(p.position_range(f64::NAN, 1.0), Interval::ENTIRE);
        assert_eq!(
            poly(&[5.0]).position_range(f64::NAN, 1.0),
            Interval::point(5.0)
        );
        assert_eq!(p.eval_interval(Interval::ENTIRE), Interval::ENTIRE);
    }

    #[test]
    fn overflowing_coefficients_stay_sound() {
        let p = poly(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e300]);
        let r = p.position_range(0.0, 1e10);
        assert!(r.hi() == f64::INFINITY || r.hi() >= 1e300);
        assert!(r.contains(0.0));
    }
}
