//! 3-vectors, 3×3 matrices and rigid transforms over any [`Scalar`], as plain
//! arrays: the inner loops of kinematics and dynamics stay allocation-free and
//! identical for `f64`, intervals and dual numbers.

use crate::scalar::Scalar;

/// A 3-vector.
pub type V3<S> = [S; 3];
/// A 3×3 matrix, row-major: `m[row][col]`.
pub type M3<S> = [[S; 3]; 3];

/// The zero vector.
#[inline(always)]
pub fn zero3<S: Scalar>() -> V3<S> {
    [S::zero(); 3]
}

/// A constant vector.
#[inline(always)]
pub fn cst3<S: Scalar>(v: [f64; 3]) -> V3<S> {
    [S::cst(v[0]), S::cst(v[1]), S::cst(v[2])]
}

/// `a + b`.
#[inline(always)]
pub fn add<S: Scalar>(a: V3<S>, b: V3<S>) -> V3<S> {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

/// `a - b`.
#[inline(always)]
pub fn sub<S: Scalar>(a: V3<S>, b: V3<S>) -> V3<S> {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `k a`.
#[inline(always)]
pub fn scale<S: Scalar>(k: S, a: V3<S>) -> V3<S> {
    [k * a[0], k * a[1], k * a[2]]
}

/// `a · b`.
#[inline(always)]
pub fn dot<S: Scalar>(a: V3<S>, b: V3<S>) -> S {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a × b`.
#[inline(always)]
pub fn cross<S: Scalar>(a: V3<S>, b: V3<S>) -> V3<S> {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `M v`.
#[inline(always)]
pub fn mat_vec<S: Scalar>(m: &M3<S>, v: V3<S>) -> V3<S> {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}

/// `A B`.
#[inline]
pub fn mat_mul<S: Scalar>(a: &M3<S>, b: &M3<S>) -> M3<S> {
    let mut r = [[S::zero(); 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    r
}

/// The identity matrix.
#[inline]
pub fn identity3<S: Scalar>() -> M3<S> {
    let (o, z) = (S::one(), S::zero());
    [[o, z, z], [z, o, z], [z, z, o]]
}

/// A rigid transform `x ↦ R x + p` (a homogeneous 4×4 matrix `[R p; 0 1]`).
#[derive(Clone, Copy, Debug)]
pub struct Transform<S> {
    /// Rotation (row-major).
    pub rot: M3<S>,
    /// Translation, m.
    pub pos: V3<S>,
}

impl<S: Scalar> Transform<S> {
    /// The identity transform.
    pub fn identity() -> Self {
        Transform {
            rot: identity3(),
            pos: zero3(),
        }
    }

    /// The composition `self ∘ other` (apply `other` first).
    #[inline]
    pub fn compose(&self, other: &Transform<S>) -> Transform<S> {
        Transform {
            rot: mat_mul(&self.rot, &other.rot),
            pos: add(mat_vec(&self.rot, other.pos), self.pos),
        }
    }

    /// The image of a point.
    #[inline]
    pub fn apply(&self, x: V3<S>) -> V3<S> {
        add(mat_vec(&self.rot, x), self.pos)
    }
}

impl Transform<f64> {
    /// The homogeneous 4×4 matrix, row-major.
    pub fn to_homogeneous(&self) -> [[f64; 4]; 4] {
        let r = &self.rot;
        let p = &self.pos;
        [
            [r[0][0], r[0][1], r[0][2], p[0]],
            [r[1][0], r[1][1], r[1][2], p[1]],
            [r[2][0], r[2][1], r[2][2], p[2]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }
}

/// `a·ka + b·kb` for exact constants, skipping zero terms (exact zeros stay
/// exact for interval scalars, and cost nothing).
#[inline(always)]
pub fn lin2<S: Scalar>(a: S, ka: f64, b: S, kb: f64) -> S {
    match (ka == 0.0, kb == 0.0) {
        (true, true) => S::zero(),
        (true, false) => b.mul_f64(kb),
        (false, true) => a.mul_f64(ka),
        (false, false) => a.mul_f64(ka) + b.mul_f64(kb),
    }
}

/// `a × k` for a constant vector `k`.
#[inline(always)]
pub fn cross_cst<S: Scalar>(a: V3<S>, k: [f64; 3]) -> V3<S> {
    [
        lin2(a[1], k[2], a[2], -k[1]),
        lin2(a[2], k[0], a[0], -k[2]),
        lin2(a[0], k[1], a[1], -k[0]),
    ]
}

/// `M v` for a constant matrix `M`, skipping its zero entries (a diagonal
/// matrix — principal axes — costs three products).
#[inline(always)]
pub fn mat_vec_cst<S: Scalar>(m: &[[f64; 3]; 3], v: V3<S>) -> V3<S> {
    if m[0][1] == 0.0
        && m[0][2] == 0.0
        && m[1][0] == 0.0
        && m[1][2] == 0.0
        && m[2][0] == 0.0
        && m[2][1] == 0.0
    {
        return [
            v[0].mul_f64(m[0][0]),
            v[1].mul_f64(m[1][1]),
            v[2].mul_f64(m[2][2]),
        ];
    }
    let row = |r: &[f64; 3]| {
        let mut acc: Option<S> = None;
        for k in 0..3 {
            if r[k] != 0.0 {
                let t = v[k].mul_f64(r[k]);
                acc = Some(match acc {
                    Some(a) => a + t,
                    None => t,
                });
            }
        }
        acc.unwrap_or_else(S::zero)
    };
    [row(&m[0]), row(&m[1]), row(&m[2])]
}

/// `k a` for an exact constant `k`.
#[inline(always)]
pub fn scale_cst<S: Scalar>(k: f64, a: V3<S>) -> V3<S> {
    [a[0].mul_f64(k), a[1].mul_f64(k), a[2].mul_f64(k)]
}
