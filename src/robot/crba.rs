//! The joint-space inertia matrix `H(q)` by the composite-rigid-body algorithm.
//!
//! Written independently of RNEA (in base-frame coordinates), so the two
//! cross-check each other. For each joint `j`, the bodies `j..n` form one
//! composite rigid body (mass `M`, first moment `h = Σ m c`, rotational inertia
//! `J` about the base origin). A unit acceleration of joint `j` (axis `u`
//! through `p`) from rest needs the force `F = u × h + M (p × u)` and the moment
//! about the origin `N = J u + h × (p × u)`; its torque on joint `i ≤ j` (axis
//! `z_i` through `o_i`) is `H_ij = z_i · (N − o_i × F)`. Rotor inertia adds
//! `Jm G²` on the diagonal. O(n²), no allocation.

use nalgebra::DMatrix;

use super::data::Data;
use super::kinematics::forward_kinematics;
use super::model::RobotModel;
use super::spatial::{M3, V3, add, cross, cst3, dot, mat_mul, mat_vec, scale, sub, zero3};
use crate::scalar::Scalar;

/// `R I Rᵀ`.
fn rotate_inertia<S: Scalar>(r: &M3<S>, i: &M3<S>) -> M3<S> {
    let ri = mat_mul(r, i);
    let mut out = [[S::zero(); 3]; 3];
    for (a, row) in out.iter_mut().enumerate() {
        for (b, x) in row.iter_mut().enumerate() {
            *x = ri[a][0] * r[b][0] + ri[a][1] * r[b][1] + ri[a][2] * r[b][2];
        }
    }
    out
}

/// Computes `H(q)` (kg·m², row-major `n×n`) into `out`. Leaves the link
/// frames of `q` in `data`.
pub fn crba<S: Scalar>(model: &RobotModel, data: &mut Data<S>, q: &[S], out: &mut [S]) {
    let n = model.dof();
    assert_eq!(out.len(), n * n, "crba: out must hold n×n entries");
    forward_kinematics(model, data, q);
    let mut mass = S::zero();
    let mut h: V3<S> = zero3();
    let mut jo: M3<S> = [[S::zero(); 3]; 3];
    let axis = |frames: &[super::spatial::Transform<S>], j: usize| -> (V3<S>, V3<S>) {
        if j == 0 {
            (cst3([0.0, 0.0, 1.0]), zero3())
        } else {
            let t = &frames[j - 1];
            ([t.rot[0][2], t.rot[1][2], t.rot[2][2]], t.pos)
        }
    };
    for j in (0..n).rev() {
        let link = &model.links[j];
        let t = data.frames[j];
        let m = S::cst(link.mass);
        let c = t.apply(cst3(link.com));
        let inertia = [
            cst3::<S>(link.inertia[0]),
            cst3::<S>(link.inertia[1]),
            cst3::<S>(link.inertia[2]),
        ];
        let iw = rotate_inertia(&t.rot, &inertia);
        // parallel-axis shift to the base origin: m (|c|² E − c cᵀ)
        let cc = dot(c, c);
        for a in 0..3 {
            for b in 0..3 {
                let mut v = iw[a][b] - m * c[a] * c[b];
                if a == b {
                    v += m * cc;
                }
                jo[a][b] += v;
            }
        }
        mass += m;
        h = add(h, scale(m, c));

        let (u, p) = axis(&data.frames, j);
        let pu = cross(p, u);
        let force = add(cross(u, h), scale(mass, pu));
        let moment = add(mat_vec(&jo, u), cross(h, pu));
        for i in 0..=j {
            let (z, o) = axis(&data.frames, i);
            let v = dot(z, sub(moment, cross(o, force)));
            out[i * n + j] = v;
            out[j * n + i] = v;
        }
        let mo = &link.motor;
        out[j * n + j] += S::cst(mo.inertia * mo.gear_ratio * mo.gear_ratio);
    }
}

/// `H(q)` as a matrix (kg·m²).
pub fn inertia_matrix(model: &RobotModel, data: &mut Data<f64>, q: &[f64]) -> DMatrix<f64> {
    let n = model.dof();
    let mut out = std::mem::take(&mut data.mat);
    crba(model, data, q, &mut out);
    let m = DMatrix::from_row_slice(n, n, &out);
    data.mat = out;
    m
}
