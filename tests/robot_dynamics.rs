//! Cross-checks of the robot dynamics (Pinocchio-style): RNEA against CRBA,
//! Christoffel symbols against finite differences and against RNEA, energy
//! conservation of the unforced plant, friction dissipates, and the interval
//! and dual evaluations enclose the point evaluations.

mod common;

use common::{Rng, random_q, random_qd, random_qdd};
use nalgebra::DVector;
use reachguard::interval::Interval;
use reachguard::robot::{
    Data, PUMA560_TOML, RobotModel, Terms, bias_torque, christoffel, coriolis_from_christoffel,
    coriolis_torque, crba, forward_dynamics, forward_kinematics, gravity_torque, inertia_matrix,
    mechanical_energy, rk4_step, rnea, rnea_terms,
};
use reachguard::scalar::Dual;

fn max_abs(v: impl IntoIterator<Item = f64>) -> f64 {
    v.into_iter().fold(0.0, |a, x| a.max(x.abs()))
}

#[test]
fn rnea_columns_equal_crba_inertia() {
    let model = RobotModel::puma560();
    let n = model.dof();
    let mut data = Data::<f64>::new(&model);
    let mut rng = Rng::new(1);
    for _ in 0..200 {
        let q = random_q(&model, &mut rng);
        let h = inertia_matrix(&model, &mut data, &q);
        let zeros = vec![0.0; n];
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            let mut col = vec![0.0; n];
            rnea_terms(&model, &mut data, &q, &zeros, &e, Terms::INERTIAL, &mut col);
            for i in 0..n {
                assert!(
                    (col[i] - h[(i, j)]).abs() < 1e-12,
                    "H[{i},{j}] at {q:?}: rnea {} crba {}",
                    col[i],
                    h[(i, j)]
                );
            }
        }
    }
}

#[test]
fn rnea_splits_into_inertia_times_acceleration_plus_bias() {
    let model = RobotModel::puma560();
    let n = model.dof();
    let mut data = Data::<f64>::new(&model);
    let mut rng = Rng::new(2);
    for _ in 0..200 {
        let (q, qd, qdd) = (
            random_q(&model, &mut rng),
            random_qd(&model, &mut rng),
            random_qdd(&model, &mut rng, 5.0),
        );
        let mut tau = vec![0.0; n];
        rnea(&model, &mut data, &q, &qd, &qdd, &mut tau);
        let mut bias = vec![0.0; n];
        bias_torque(&model, &mut data, &q, &qd, &mut bias);
        let h = inertia_matrix(&model, &mut data, &q);
        let hq = &h * DVector::from_column_slice(&qdd);
        for i in 0..n {
            assert!((tau[i] - hq[i] - bias[i]).abs() < 1e-12 * (1.0 + tau[i].abs()));
        }
        // and the bias is C q̇ + g
        let mut g = vec![0.0; n];
        gravity_torque(&model, &mut data, &q, &mut g);
        let mut c = vec![0.0; n];
        coriolis_torque(&model, &mut data, &q, &qd, &mut c);
        for i in 0..n {
            assert!((bias[i] - g[i] - c[i]).abs() < 1e-12);
        }
    }
}

#[test]
fn inertia_is_symmetric_positive_definite() {
    let model = RobotModel::puma560();
    let mut data = Data::<f64>::new(&model);
    let mut rng = Rng::new(3);
    for _ in 0..500 {
        let q = random_q(&model, &mut rng);
        let h = inertia_matrix(&model, &mut data, &q);
        assert!((&h - h.transpose()).amax() < 1e-15);
        let eig = h.clone().symmetric_eigen();
        let min = eig.eigenvalues.min();
        // rotor inertia alone gives every joint at least Jm·G² ≈ 0.17 kg·m²
        assert!(min > 0.1, "min eigenvalue {min} at {q:?}");
    }
}

#[test]
fn christoffel_symbols_match_finite_differences_and_rnea() {
    let model = RobotModel::puma560();
    let n = model.dof();
    let mut data = Data::<f64>::new(&model);
    let mut ddata = Data::<Dual<f64>>::new(&model);
    let mut rng = Rng::new(4);
    for _ in 0..50 {
        let q = random_q(&model, &mut rng);
        let mut gamma = vec![0.0; n * n * n];
        christoffel(&model, &mut ddata, &q, &mut gamma);
        // ∂H/∂q_k by central differences
        let h = 1e-6;
        let dh: Vec<_> = (0..n)
            .map(|k| {
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[k] += h;
                qm[k] -= h;
                (inertia_matrix(&model, &mut data, &qp) - inertia_matrix(&model, &mut data, &qm))
                    / (2.0 * h)
            })
            .collect();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    let fd = 0.5 * (dh[k][(i, j)] + dh[j][(i, k)] - dh[i][(j, k)]);
                    let g = gamma[(i * n + j) * n + k];
                    assert!((fd - g).abs() < 1e-7, "Γ[{i}{j}{k}] dual {g} fd {fd}");
                }
            }
        }
        // Σ Γ q̇ q̇ = C(q, q̇) q̇ from RNEA
        let qd = random_qd(&model, &mut rng);
        let mut c1 = vec![0.0; n];
        coriolis_from_christoffel(&gamma, &qd, &mut c1);
        let mut c2 = vec![0.0; n];
        coriolis_torque(&model, &mut data, &q, &qd, &mut c2);
        for i in 0..n {
            assert!(
                (c1[i] - c2[i]).abs() < 1e-12,
                "C q̇[{i}]: {} vs {}",
                c1[i],
                c2[i]
            );
        }
    }
}

/// Energy drift of the unforced, frictionless plant over `t_end` with step `h`.
fn energy_drift(model: &RobotModel, h: f64, t_end: f64) -> f64 {
    let n = model.dof();
    let mut data = Data::<f64>::new(model);
    let mut q = vec![0.1, 0.5, -1.0, 0.3, 0.6, 0.2];
    let mut qd = vec![0.8, -0.5, 0.6, 1.0, -1.2, 1.5];
    let e0 = mechanical_energy(model, &mut data, &q, &qd);
    let mut zero = |_: f64, _: &[f64], _: &[f64], tau: &mut [f64]| tau.fill(0.0);
    let steps = (t_end / h).round() as usize;
    let mut worst: f64 = 0.0;
    for s in 0..steps {
        rk4_step(
            model,
            &mut data,
            &mut zero,
            s as f64 * h,
            h,
            &mut q,
            &mut qd,
        )
        .unwrap();
        let e = mechanical_energy(model, &mut data, &q, &qd);
        worst = worst.max((e - e0).abs());
    }
    assert_eq!(q.len(), n);
    worst
}

#[test]
fn unforced_frictionless_simulation_conserves_energy() {
    let model = RobotModel::puma560();
    let d4 = energy_drift(&model, 4e-3, 1.0);
    let d2 = energy_drift(&model, 2e-3, 1.0);
    let d1 = energy_drift(&model, 1e-3, 1.0);
    // the arm falls and swings: energy moves between kinetic and potential
    // (tens of joules), but the total stays put
    assert!(d1 < 1e-6, "drift {d1} J at h = 1 ms");
    // RK4: the drift shrinks like h⁴ (a factor ~16 per halving; ask for 6)
    assert!(d2 < d4 / 6.0 && d1 < d2 / 6.0, "drifts {d4} {d2} {d1}");
}

fn puma_with_friction() -> RobotModel {
    let text = PUMA560_TOML.replace("friction = false", "friction = true");
    RobotModel::from_toml_str(&text, "<friction>").unwrap()
}

#[test]
fn friction_dissipates_energy() {
    let model = puma_with_friction();
    let plain = RobotModel::puma560();
    let n = model.dof();
    let mut data = Data::<f64>::new(&model);
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let (q, qd) = (random_q(&model, &mut rng), random_qd(&model, &mut rng));
        let mut with = vec![0.0; n];
        let mut without = vec![0.0; n];
        bias_torque(&model, &mut data, &q, &qd, &mut with);
        bias_torque(&plain, &mut data, &q, &qd, &mut without);
        for i in 0..n {
            let f = with[i] - without[i];
            // the motors must push against friction: f·q̇ ≥ 0
            assert!(
                f * qd[i] >= 0.0,
                "joint {i}: friction {f} at speed {}",
                qd[i]
            );
            // viscous part B·G²·q̇ plus Coulomb |G|·|Tc| at most
            let m = &model.links[i].motor;
            let bound = m.viscous * m.gear_ratio.powi(2) * qd[i].abs()
                + m.gear_ratio.abs() * m.coulomb[0].max(-m.coulomb[1]);
            assert!(f.abs() <= bound + 1e-12);
        }
    }
    // and the unforced plant loses energy
    let mut q = vec![0.0, 0.3, -0.5, 0.0, 0.2, 0.0];
    let mut qd = vec![1.0, 0.5, -0.5, 1.0, 1.0, 1.0];
    let e0 = mechanical_energy(&model, &mut data, &q, &qd);
    let mut zero = |_: f64, _: &[f64], _: &[f64], tau: &mut [f64]| tau.fill(0.0);
    for s in 0..200 {
        rk4_step(
            &model,
            &mut data,
            &mut zero,
            s as f64 * 1e-3,
            1e-3,
            &mut q,
            &mut qd,
        )
        .unwrap();
    }
    assert!(mechanical_energy(&model, &mut data, &q, &qd) < e0 - 0.1);
}

#[test]
fn forward_dynamics_inverts_rnea() {
    let model = puma_with_friction();
    let n = model.dof();
    let mut data = Data::<f64>::new(&model);
    let mut rng = Rng::new(6);
    for _ in 0..200 {
        let (q, qd, qdd) = (
            random_q(&model, &mut rng),
            random_qd(&model, &mut rng),
            random_qdd(&model, &mut rng, 5.0),
        );
        let mut tau = vec![0.0; n];
        rnea(&model, &mut data, &q, &qd, &qdd, &mut tau);
        let back = forward_dynamics(&model, &mut data, &q, &qd, &tau).unwrap();
        assert!(max_abs((0..n).map(|i| back[i] - qdd[i])) < 1e-10);
    }
}

/// A random sub-box of the joint limits of width up to `w` rad per joint,
/// and a random point in it.
fn sub_box(lo: f64, hi: f64, w: f64, rng: &mut Rng) -> (Interval, f64) {
    let width = rng.uniform(0.0, w);
    let a = rng.uniform(lo, (hi - width).max(lo));
    let b = Interval::new(a, a + width).unwrap();
    let t = rng.unit();
    (b, (a + t * width).clamp(b.lo(), b.hi()))
}

#[test]
fn interval_dynamics_enclose_point_dynamics() {
    for model in [RobotModel::puma560(), puma_with_friction()] {
        let n = model.dof();
        let mut pdata = Data::<f64>::new(&model);
        let mut idata = Data::<Interval>::new(&model);
        let mut pdual = Data::<Dual<f64>>::new(&model);
        let mut idual = Data::<Dual<Interval>>::new(&model);
        let mut rng = Rng::new(7);
        for round in 0..200 {
            let w = [0.001, 0.05, 0.3][round % 3];
            let mut qb = Vec::new();
            let mut qdb = Vec::new();
            let mut qddb = Vec::new();
            for l in &model.links {
                qb.push(sub_box(l.limits.q_min, l.limits.q_max, w, &mut rng).0);
                let v = l.limits.qd_max;
                qdb.push(sub_box(-v, v, w, &mut rng).0);
                qddb.push(sub_box(-5.0, 5.0, w, &mut rng).0);
            }
            let mut tau_i = vec![Interval::ZERO; n];
            rnea(&model, &mut idata, &qb, &qdb, &qddb, &mut tau_i);
            let mut h_i = vec![Interval::ZERO; n * n];
            crba(&model, &mut idata, &qb, &mut h_i);
            let frames_i = forward_kinematics(&model, &mut idata, &qb).to_vec();
            let mut gam_i = vec![Interval::ZERO; n * n * n];
            christoffel(&model, &mut idual, &qb, &mut gam_i);
            for _ in 0..20 {
                let pick = |b: &[Interval], rng: &mut Rng| -> Vec<f64> {
                    b.iter()
                        .map(|i| (i.lo() + rng.unit() * (i.hi() - i.lo())).clamp(i.lo(), i.hi()))
                        .collect()
                };
                let (q, qd, qdd) = (
                    pick(&qb, &mut rng),
                    pick(&qdb, &mut rng),
                    pick(&qddb, &mut rng),
                );
                let mut tau = vec![0.0; n];
                rnea(&model, &mut pdata, &q, &qd, &qdd, &mut tau);
                for i in 0..n {
                    assert!(
                        tau_i[i].contains(tau[i]),
                        "τ[{i}] {:?} ∌ {}",
                        tau_i[i],
                        tau[i]
                    );
                }
                let h = inertia_matrix(&model, &mut pdata, &q);
                for i in 0..n {
                    for j in 0..n {
                        assert!(h_i[i * n + j].contains(h[(i, j)]));
                    }
                }
                let frames = forward_kinematics(&model, &mut pdata, &q).to_vec();
                for (fi, fp) in frames_i.iter().zip(&frames) {
                    for a in 0..3 {
                        assert!(fi.pos[a].contains(fp.pos[a]));
                        for b in 0..3 {
                            assert!(fi.rot[a][b].contains(fp.rot[a][b]));
                        }
                    }
                }
                let mut gam = vec![0.0; n * n * n];
                christoffel(&model, &mut pdual, &q, &mut gam);
                for (gi, gp) in gam_i.iter().zip(&gam) {
                    assert!(gi.contains(*gp));
                }
            }
            // and the enclosure is not absurd for narrow boxes
            if w == 0.001 {
                for t in &tau_i {
                    assert!(t.width() < 5.0, "τ width {t:?} for a 1 mrad box");
                }
            }
        }
    }
}

#[test]
fn interval_evaluation_at_a_point_is_tight() {
    let model = RobotModel::puma560();
    let n = model.dof();
    let mut pdata = Data::<f64>::new(&model);
    let mut idata = Data::<Interval>::new(&model);
    let mut rng = Rng::new(8);
    for _ in 0..100 {
        let (q, qd, qdd) = (
            random_q(&model, &mut rng),
            random_qd(&model, &mut rng),
            random_qdd(&model, &mut rng, 5.0),
        );
        let iv = |v: &[f64]| v.iter().map(|&x| Interval::point(x)).collect::<Vec<_>>();
        let mut ti = vec![Interval::ZERO; n];
        rnea(&model, &mut idata, &iv(&q), &iv(&qd), &iv(&qdd), &mut ti);
        let mut tp = vec![0.0; n];
        rnea(&model, &mut pdata, &q, &qd, &qdd, &mut tp);
        for i in 0..n {
            assert!(ti[i].contains(tp[i]));
            // interval and point evaluation agree at 1e-12
            assert!(
                ti[i].width() < 1e-12 * (1.0 + tp[i].abs()),
                "width {}",
                ti[i].width()
            );
        }
    }
}
