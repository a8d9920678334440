//! Which joints the cell table must grid: the joints `H(q)` and `g(q)` depend on.
//!
//! The paper (Sec. VI) partitions the whole joint space; most of it is wasted
//! on joints the dynamics ignore. For a serial arm on a fixed base, `H` never
//! depends on `q1` (a rotation of the whole arm about joint 1's axis), and `g`
//! does not either when gravity is along that axis; the last joint of the
//! PUMA 560 turns a link that is symmetric about its axis. So the PUMA's table
//! grids `q2..q5` only.
//!
//! Two questions, answered separately:
//! * **Does it vary?** — numerically: `H` and `g` (the robot module's `crba`
//!   and `gravity_torque` in `f64`) are compared at deterministic sample
//!   configurations with `q_j` moved across its range. This decides where the
//!   presets put cells.
//! * **Is it proven not to?** — structurally, exactly, from the parameters:
//!   *base joint*: `H` is invariant under joint 1 always, `g` when gravity has
//!   no component across joint 1's axis (`g_x = g_y = 0` exactly);
//!   *symmetric tail*: joint `j` moves one body symmetric about its axis
//!   (centre of mass on the axis, inertia `Ixx = Iyy` with zero products in the
//!   axis frame, exact for right-angle twists) and only massless bodies after it.
//!
//! Only a proven joint may be left out of the grid (it is then evaluated at one
//! point, which is sound because the real dynamics do not change with it). A
//! joint that does not vary numerically but has no proof is gridded with one
//! cell spanning its limits — sound, never a guess.

use crate::robot::{Data, RobotModel, Twist, crba, gravity_torque};

/// Why a joint provably does not influence `H(q)` and `g(q)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Invariance {
    /// The first joint of a fixed-base arm, with gravity along its axis.
    BaseJointAlongGravity,
    /// The joint moves a single body symmetric about its axis (and massless
    /// bodies only after it).
    SymmetricTail,
}

/// How one joint enters the dynamics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct JointRole {
    /// `H(q)` changed numerically when this joint moved.
    pub inertia_varies: bool,
    /// `g(q)` changed numerically when this joint moved.
    pub gravity_varies: bool,
    /// A structural proof that neither `H` nor `g` depends on this joint.
    pub invariance: Option<Invariance>,
}

impl JointRole {
    /// Whether the dynamics were seen to change with this joint.
    pub fn varies(&self) -> bool {
        self.inertia_varies || self.gravity_varies
    }

    /// Whether the table must grid this joint: it varies, or is not proven
    /// invariant.
    pub fn needs_grid(&self) -> bool {
        self.varies() || self.invariance.is_none()
    }
}

/// The role of every joint of a model.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JointDependence {
    /// One entry per joint, base to tip.
    pub joints: Vec<JointRole>,
}

/// Relative tolerance of the numeric variation test (rounding is ~1e-16).
const VARIATION_TOL: f64 = 1e-9;
/// Sample configurations of the numeric test.
const SAMPLES: usize = 12;
/// Values each joint is moved to per sample.
const MOVES: usize = 5;

impl JointDependence {
    /// Analyses `model`: numeric variation of `H` and `g` per joint, and the
    /// structural invariance proofs.
    pub fn analyse(model: &RobotModel) -> JointDependence {
        let n = model.dof();
        let mut data = Data::<f64>::new(model);
        let mut rng = 0x5EED_CE11_u64;
        let mut unit = move || {
            // SplitMix64
            rng = rng.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = rng;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let limits: Vec<(f64, f64)> = model
            .links
            .iter()
            .map(|l| (l.limits.q_min, l.limits.q_max))
            .collect();
        let mut inertia_varies = vec![false; n];
        let mut gravity_varies = vec![false; n];
        let (mut h0, mut h1) = (vec![0.0; n * n], vec![0.0; n * n]);
        let (mut g0, mut g1) = (vec![0.0; n], vec![0.0; n]);
        for _ in 0..SAMPLES {
            let q: Vec<f64> = limits
                .iter()
                .map(|&(lo, hi)| lo + (hi - lo) * unit())
                .collect();
            crba(model, &mut data, &q, &mut h0);
            gravity_torque(model, &mut data, &q, &mut g0);
            let hscale = 1.0 + h0.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let gscale = 1.0 + g0.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for j in 0..n {
                let (lo, hi) = limits[j];
                for _ in 0..MOVES {
                    let mut qm = q.clone();
                    qm[j] = lo + (hi - lo) * unit();
                    crba(model, &mut data, &qm, &mut h1);
                    gravity_torque(model, &mut data, &qm, &mut g1);
                    let dh = h0
                        .iter()
                        .zip(&h1)
                        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                    let dg = g0
                        .iter()
                        .zip(&g1)
                        .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
                    inertia_varies[j] |= dh > VARIATION_TOL * hscale;
                    gravity_varies[j] |= dg > VARIATION_TOL * gscale;
                }
            }
        }
        let joints = (0..n)
            .map(|j| JointRole {
                inertia_varies: inertia_varies[j],
                gravity_varies: gravity_varies[j],
                invariance: prove_invariance(model, j),
            })
            .collect();
        JointDependence { joints }
    }

    /// The joints the dynamics were seen to depend on (0-based; PUMA 560:
    /// `[1, 2, 3, 4]`, i.e. `q2..q5`).
    pub fn dependent_joints(&self) -> Vec<usize> {
        (0..self.joints.len())
            .filter(|&j| self.joints[j].varies())
            .collect()
    }

    /// The joints that must be gridded (dependent, or not proven invariant).
    pub fn gridded_joints(&self) -> Vec<usize> {
        (0..self.joints.len())
            .filter(|&j| self.joints[j].needs_grid())
            .collect()
    }
}

/// Whether a link carries no mass and no inertia at all.
fn massless(link: &crate::robot::Link) -> bool {
    link.mass == 0.0 && link.inertia.iter().flatten().all(|&v| v == 0.0)
}

/// A structural proof that `H` and `g` do not depend on joint `j`, if one applies.
fn prove_invariance(model: &RobotModel, j: usize) -> Option<Invariance> {
    let n = model.dof();
    if j == 0 {
        // Rotating the whole arm about the fixed axis z0 is an isometry that
        // fixes z0: kinetic energy (H) is unchanged; potential energy is
        // unchanged iff gravity is parallel to z0.
        return (model.gravity[0] == 0.0 && model.gravity[1] == 0.0)
            .then_some(Invariance::BaseJointAlongGravity);
    }
    if !model.links[j + 1..n].iter().all(massless) {
        return None;
    }
    let link = &model.links[j];
    if massless(link) {
        return Some(Invariance::SymmetricTail);
    }
    // Body j seen from frame j-1 (before Rz(θ)): x ↦ (a, 0, d) + Rx(α) x.
    // Rx(α) for right-angle twists is a signed permutation: exact.
    let dh = &link.dh;
    let perm: [[f64; 3]; 3] = match dh.twist {
        Twist::Zero => [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        Twist::PlusQuarter => [[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]],
        Twist::MinusQuarter => [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]],
        Twist::Half => [[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]],
        Twist::General => return None,
    };
    let mv = |v: [f64; 3]| -> [f64; 3] {
        [0, 1, 2].map(|r| perm[r][0] * v[0] + perm[r][1] * v[1] + perm[r][2] * v[2])
    };
    let c = mv(link.com);
    // centre of mass on the axis z_{j-1}: x = a + c_x = 0, y = 0 (exact tests)
    let com_on_axis = link.mass == 0.0 || (dh.a + c[0] == 0.0 && c[1] == 0.0);
    // P I Pᵀ (entries are sums of ± single products: exact)
    let mut ip = [[0.0; 3]; 3];
    for (r, row) in ip.iter_mut().enumerate() {
        for (s, x) in row.iter_mut().enumerate() {
            let mut acc = 0.0;
            for a in 0..3 {
                for b in 0..3 {
                    acc += perm[r][a] * link.inertia[a][b] * perm[s][b];
                }
            }
            *x = acc;
        }
    }
    let symmetric = ip[0][0] == ip[1][1]
        && ip[0][1] == 0.0
        && ip[0][2] == 0.0
        && ip[1][2] == 0.0
        && ip[1][0] == 0.0
        && ip[2][0] == 0.0
        && ip[2][1] == 0.0;
    (com_on_axis && symmetric).then_some(Invariance::SymmetricTail)
}
