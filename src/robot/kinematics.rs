//! Forward kinematics in standard Denavit–Hartenberg form, over any scalar.
//!
//! `A_i(q_i) = Rot_z(θ_i) Trans_z(d_i) Trans_x(a_i) Rot_x(α_i)` with
//! `θ_i = q_i + offset_i`, and `F_i(q) = A_1 ⋯ A_i`, the base → link-`i`
//! transform `F(q)` of the paper's Sec. IV-B. Over intervals the result
//! encloses every transform reachable from the joint box; over dual numbers it
//! carries `∂F/∂q` along the seeded direction (the Jacobian tensor of eq. 6).
//!
//! The link rotation `^{i-1}R_i = Rz(θ) Rx(α)` is applied factor by factor:
//! `Rz` costs four products, and `Rx(α)` for the right-angle twists of
//! industrial arms is a signed permutation — exact and free, which keeps the
//! interval enclosures tight as well as fast.

use super::data::Data;
use super::model::{Dh, RobotModel, Twist};
use super::spatial::{M3, Transform, V3};
use crate::scalar::Scalar;

/// The joint angle `θ = q + offset` (no rounding when the offset is zero).
#[inline(always)]
pub(crate) fn joint_angle<S: Scalar>(dh: &Dh, q: S) -> S {
    if dh.offset == 0.0 {
        q
    } else {
        q + S::cst(dh.offset)
    }
}

/// `Rx(α) u`.
#[inline(always)]
pub(crate) fn rx<S: Scalar>(dh: &Dh, u: V3<S>) -> V3<S> {
    match dh.twist {
        Twist::Zero => u,
        Twist::PlusQuarter => [u[0], -u[2], u[1]],
        Twist::MinusQuarter => [u[0], u[2], -u[1]],
        Twist::Half => [u[0], -u[1], -u[2]],
        Twist::General => {
            let (sa, ca) = (S::param(dh.sin_alpha), S::param(dh.cos_alpha));
            [u[0], ca * u[1] - sa * u[2], sa * u[1] + ca * u[2]]
        }
    }
}

/// `Rx(α)ᵀ u`.
#[inline(always)]
pub(crate) fn rx_t<S: Scalar>(dh: &Dh, u: V3<S>) -> V3<S> {
    match dh.twist {
        Twist::Zero => u,
        Twist::PlusQuarter => [u[0], u[2], -u[1]],
        Twist::MinusQuarter => [u[0], -u[2], u[1]],
        Twist::Half => [u[0], -u[1], -u[2]],
        Twist::General => {
            let (sa, ca) = (S::param(dh.sin_alpha), S::param(dh.cos_alpha));
            [u[0], ca * u[1] + sa * u[2], ca * u[2] - sa * u[1]]
        }
    }
}

/// `^{i-1}R_i v = Rz(θ) Rx(α) v`, with `(s, c) = (sin θ, cos θ)`.
#[inline(always)]
pub(crate) fn rot_apply<S: Scalar>(dh: &Dh, s: S, c: S, v: V3<S>) -> V3<S> {
    let u = rx(dh, v);
    [c * u[0] - s * u[1], s * u[0] + c * u[1], u[2]]
}

/// `^{i-1}R_iᵀ v = Rx(α)ᵀ Rz(θ)ᵀ v`.
#[inline(always)]
pub(crate) fn rot_t_apply<S: Scalar>(dh: &Dh, s: S, c: S, v: V3<S>) -> V3<S> {
    rx_t(dh, [c * v[0] + s * v[1], c * v[1] - s * v[0], v[2]])
}

/// `z_{i-1}` seen in frame `i`: `Rᵀ (0, 0, 1) = (0, sin α, cos α)`; the
/// torque of joint `i` is `n · (Rᵀ z)`.
#[inline(always)]
pub(crate) fn joint_axis_component<S: Scalar>(dh: &Dh, n: V3<S>) -> S {
    match dh.twist {
        Twist::Zero => n[2],
        Twist::PlusQuarter => n[1],
        Twist::MinusQuarter => -n[1],
        Twist::Half => -n[2],
        Twist::General => n[1] * S::param(dh.sin_alpha) + n[2] * S::param(dh.cos_alpha),
    }
}

/// The full rotation matrix `^{i-1}R_i` of one DH link, from `sin θ`, `cos θ`.
#[inline]
pub(crate) fn dh_rotation<S: Scalar>(dh: &Dh, s: S, c: S) -> M3<S> {
    // columns are the images of the unit vectors
    let e = |k: usize| {
        let mut v = [S::zero(); 3];
        v[k] = S::one();
        rot_apply(dh, s, c, v)
    };
    let (c0, c1, c2) = (e(0), e(1), e(2));
    [
        [c0[0], c1[0], c2[0]],
        [c0[1], c1[1], c2[1]],
        [c0[2], c1[2], c2[2]],
    ]
}

/// The transform `A_i(q_i)` of one link.
#[inline]
pub fn link_transform<S: Scalar>(dh: &Dh, q: S) -> Transform<S> {
    let (s, c) = joint_angle(dh, q).sin_cos();
    Transform {
        rot: dh_rotation(dh, s, c),
        pos: [c.mul_f64(dh.a), s.mul_f64(dh.a), S::cst(dh.d)],
    }
}

/// `T ∘ A(θ)`, exploiting the DH structure: `R Rz(θ)` mixes two columns,
/// `Rx(α)` permutes (right-angle twists) or mixes the other two, and the
/// origin moves by `a·(c r₀ + s r₁) + d·r₂`. (`reach/frames.rs` repeats this
/// structure in midpoint–radius floats for the linearisation; keep the two
/// in step.)
#[inline]
fn compose_dh<S: Scalar>(t: &Transform<S>, dh: &Dh, s: S, c: S) -> Transform<S> {
    let r = &t.rot;
    let col = |k: usize| [r[0][k], r[1][k], r[2][k]];
    let (r0, r1, r2) = (col(0), col(1), col(2));
    let m0 = [
        c * r0[0] + s * r1[0],
        c * r0[1] + s * r1[1],
        c * r0[2] + s * r1[2],
    ];
    let m1 = [
        c * r1[0] - s * r0[0],
        c * r1[1] - s * r0[1],
        c * r1[2] - s * r0[2],
    ];
    let neg = |v: V3<S>| [-v[0], -v[1], -v[2]];
    let (n1, n2) = match dh.twist {
        Twist::Zero => (m1, r2),
        Twist::PlusQuarter => (r2, neg(m1)),
        Twist::MinusQuarter => (neg(r2), m1),
        Twist::Half => (neg(m1), neg(r2)),
        Twist::General => {
            let (sa, ca) = (S::param(dh.sin_alpha), S::param(dh.cos_alpha));
            (
                [
                    ca * m1[0] + sa * r2[0],
                    ca * m1[1] + sa * r2[1],
                    ca * m1[2] + sa * r2[2],
                ],
                [
                    ca * r2[0] - sa * m1[0],
                    ca * r2[1] - sa * m1[1],
                    ca * r2[2] - sa * m1[2],
                ],
            )
        }
    };
    let p = &t.pos;
    let pos = [
        p[0] + m0[0].mul_f64(dh.a) + r2[0].mul_f64(dh.d),
        p[1] + m0[1].mul_f64(dh.a) + r2[1].mul_f64(dh.d),
        p[2] + m0[2].mul_f64(dh.a) + r2[2].mul_f64(dh.d),
    ];
    Transform {
        rot: [
            [m0[0], n1[0], n2[0]],
            [m0[1], n1[1], n2[1]],
            [m0[2], n1[2], n2[2]],
        ],
        pos,
    }
}

/// Computes every base → link-`i` transform for joint values `q` (rad) into
/// `data` and returns them (`frames[i]` is frame `i+1`, the frame of link `i+1`).
pub fn forward_kinematics<'a, S: Scalar>(
    model: &RobotModel,
    data: &'a mut Data<S>,
    q: &[S],
) -> &'a [Transform<S>] {
    assert_eq!(
        q.len(),
        model.dof(),
        "forward_kinematics: q has the wrong length"
    );
    let mut t = Transform::identity();
    for (i, link) in model.links.iter().enumerate() {
        let (s, c) = joint_angle(&link.dh, q[i]).sin_cos();
        t = compose_dh(&t, &link.dh, s, c);
        data.frames[i] = t;
    }
    &data.frames
}
