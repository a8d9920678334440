//! Cell table soundness (paper Sec. VI): point dynamics at random states lie
//! inside the table's enclosures, its torque bounds and the direct engine's,
//! for states inside single cells and boxes spanning many cells, with and
//! without friction; `W` bounds `|H⁻¹(q)|·τ_ME`.
//!
//! Point values come from the robot module (`crba`, `gravity_torque`,
//! `christoffel`, `rnea` in `f64`, nalgebra's inverse) — code independent of
//! the table's link-frame sweep. They carry their own rounding error
//! (≲1e-13 relative), hence the tiny slack in [`near`].

mod common;

use std::sync::OnceLock;

use common::{Rng, random_q};
use nalgebra::DMatrix;
use reachguard::cells::{
    CellTable, GridSpec, TorqueEngine, direct_torque_bounds, torque_bounds, w_bound,
};
use reachguard::interval::Interval;
use reachguard::robot::{Data, PUMA560_TOML, RobotModel, christoffel, crba, gravity_torque, rnea};
use reachguard::scalar::Dual;
use std::sync::Arc;

/// `v` lies in `t`, up to the rounding of the point computation.
fn near(t: Interval, v: f64) -> bool {
    t.inflate(1e-11 * (1.0 + v.abs())).contains(v)
}

struct Fixture {
    model: RobotModel,
    table: CellTable,
}

fn puma() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let model = RobotModel::puma560();
        let spec = GridSpec::parse("9x9x3x3", &model).unwrap();
        let table = CellTable::build(&model, &spec, |_, _| {}).unwrap();
        Fixture { model, table }
    })
}

fn puma_friction() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let text = PUMA560_TOML.replace("friction = false", "friction = true");
        let model = RobotModel::from_toml_str(&text, "<friction>").unwrap();
        assert!(model.friction);
        let spec = GridSpec::parse("5x5x2x2", &model).unwrap();
        let table = CellTable::build(&model, &spec, |_, _| {}).unwrap();
        Fixture { model, table }
    })
}

/// A uniform sample of `b` (a point interval gives its point).
fn sample(b: Interval, rng: &mut Rng) -> f64 {
    rng.uniform(b.lo(), b.hi()).clamp(b.lo(), b.hi())
}

struct Point {
    h: DMatrix<f64>,
    g: Vec<f64>,
    gamma: Vec<f64>,
}

fn point_dynamics(model: &RobotModel, q: &[f64]) -> Point {
    let n = model.dof();
    let mut data = Data::<f64>::new(model);
    let mut hf = vec![0.0; n * n];
    crba(model, &mut data, q, &mut hf);
    let mut g = vec![0.0; n];
    gravity_torque(model, &mut data, q, &mut g);
    let mut dd = Data::<Dual<f64>>::new(model);
    let mut gamma = vec![0.0; n * n * n];
    christoffel(model, &mut dd, q, &mut gamma);
    Point {
        h: DMatrix::from_row_slice(n, n, &hf),
        g,
        gamma,
    }
}

#[test]
fn every_cell_encloses_the_dynamics_inside_it() {
    let Fixture { model, table } = puma();
    let n = model.dof();
    let mut rng = Rng::new(2015);
    for s in 0..3000 {
        let cell = (rng.next_u64() as usize) % table.cell_count();
        let b = table.cell_box(cell).unwrap();
        let enc = table.cell(cell).unwrap();
        // ungridded joints (q1, q6) anywhere in their limits: the table
        // claims the dynamics do not depend on them
        let mut q: Vec<f64> = b.iter().map(|&x| sample(x, &mut rng)).collect();
        for j in [0, 5] {
            let l = &model.links[j].limits;
            q[j] = rng.uniform(l.q_min, l.q_max);
        }
        // clamp into the limits (the cell box is one ulp wider)
        for (x, l) in q.iter_mut().zip(&model.links) {
            *x = x.clamp(l.limits.q_min, l.limits.q_max);
        }
        let p = point_dynamics(model, &q);
        let hinv = p.h.clone().try_inverse().expect("H invertible");
        for i in 0..n {
            assert!(
                near(enc.g[i], p.g[i]),
                "sample {s} cell {cell} g[{i}] {} ∉ {:?}",
                p.g[i],
                enc.g[i]
            );
            for j in 0..n {
                assert!(
                    near(enc.h[(i, j)], p.h[(i, j)]),
                    "sample {s} cell {cell} H[{i},{j}]"
                );
                let v = hinv[(i, j)];
                assert!(
                    enc.h_inv[(i, j)]
                        .inflate(1e-9 * (1.0 + v.abs()))
                        .contains(v),
                    "sample {s} cell {cell} H⁻¹[{i},{j}] {v} ∉ {:?}",
                    enc.h_inv[(i, j)]
                );
                for k in 0..n {
                    let e = (i * n + j) * n + k;
                    assert!(
                        near(enc.gamma[e], p.gamma[e]),
                        "sample {s} cell {cell} Γ[{i}{j}{k}]"
                    );
                }
            }
        }
    }
}

/// A random box: centre anywhere inside the limits, half-width up to `rmax`
/// (clipped to the limits).
fn random_q_box(model: &RobotModel, rng: &mut Rng, rmax: f64) -> Vec<Interval> {
    let c = random_q(model, rng);
    c.iter()
        .zip(&model.links)
        .map(|(&x, l)| {
            let r = rng.uniform(0.0, rmax);
            let lo = (x - r).max(l.limits.q_min);
            let hi = (x + r).min(l.limits.q_max);
            Interval::new(lo, hi).unwrap()
        })
        .collect()
}

fn random_box(n: usize, rng: &mut Rng, cmax: f64, rmax: f64) -> Vec<Interval> {
    (0..n)
        .map(|_| Interval::centered(rng.uniform(-cmax, cmax), rng.uniform(0.0, rmax)))
        .collect()
}

fn check_torques(fx: &Fixture, seed: u64, boxes: usize, rmax_q: f64) -> (usize, usize) {
    let Fixture { model, table } = fx;
    let n = model.dof();
    let mut rng = Rng::new(seed);
    let mut idata = Data::<Interval>::new(model);
    let mut data = Data::<f64>::new(model);
    let mut tau = vec![0.0; n];
    let engine = TorqueEngine::table(Arc::new(table.clone()), model).unwrap();
    let (mut many, mut few) = (0, 0);
    for bi in 0..boxes {
        let qb = random_q_box(model, &mut rng, rmax_q);
        let qdb = random_box(n, &mut rng, 1.4, 0.2);
        let nub = random_box(n, &mut rng, 4.0, 1.0);
        let cells = table.lookup(&qb).unwrap().cells;
        if cells > reachguard::cells::PER_CELL_LIMIT {
            many += 1
        } else {
            few += 1
        }
        let t = torque_bounds(table, &qb, &qdb, &nub).unwrap();
        let te = engine
            .torque_bounds(model, &mut idata, &qb, &qdb, &nub)
            .unwrap();
        assert_eq!(t, te);
        let d = direct_torque_bounds(model, &mut idata, &qb, &qdb, &nub).unwrap();
        let both = TorqueEngine::intersection(Arc::new(table.clone()), model)
            .unwrap()
            .torque_bounds(model, &mut idata, &qb, &qdb, &nub)
            .unwrap();
        for i in 0..n {
            assert!(t[i].contains_interval(both[i]) && d[i].contains_interval(both[i]));
        }
        let enc = table.lookup(&qb).unwrap();
        for _ in 0..8 {
            let q: Vec<f64> = qb.iter().map(|&b| sample(b, &mut rng)).collect();
            let qd: Vec<f64> = qdb.iter().map(|&b| sample(b, &mut rng)).collect();
            let nu: Vec<f64> = nub.iter().map(|&b| sample(b, &mut rng)).collect();
            rnea(model, &mut data, &q, &qd, &nu, &mut tau);
            let p = point_dynamics(model, &q);
            for i in 0..n {
                assert!(
                    near(t[i], tau[i]),
                    "box {bi}: table τ[{i}] {} ∉ {:?} ({cells} cells)",
                    tau[i],
                    t[i]
                );
                assert!(
                    near(d[i], tau[i]),
                    "box {bi}: direct τ[{i}] {} ∉ {:?}",
                    tau[i],
                    d[i]
                );
                assert!(near(both[i], tau[i]), "box {bi}: intersection τ[{i}]");
                assert!(near(enc.g[i], p.g[i]), "box {bi}: hull g[{i}]");
                for j in 0..n {
                    assert!(
                        near(enc.h[(i, j)], p.h[(i, j)]),
                        "box {bi}: hull H[{i},{j}]"
                    );
                    for k in 0..n {
                        let e = (i * n + j) * n + k;
                        assert!(
                            near(enc.gamma[e], p.gamma[e]),
                            "box {bi}: hull Γ[{i}{j}{k}]"
                        );
                    }
                }
            }
        }
    }
    (many, few)
}

#[test]
fn torque_bounds_contain_rnea_in_small_boxes() {
    let (_, few) = check_torques(puma(), 7, 800, 0.02);
    assert!(few > 0);
}

#[test]
fn torque_bounds_contain_rnea_in_boxes_spanning_many_cells() {
    let (many, few) = check_torques(puma(), 8, 300, 0.8);
    assert!(
        many > 10 && few > 10,
        "both evaluation paths exercised: {many} / {few}"
    );
}

#[test]
fn torque_bounds_contain_rnea_with_friction() {
    let fx = puma_friction();
    assert!(fx.table.has_friction());
    check_torques(fx, 9, 300, 0.3);
    // velocity boxes straddling zero (Coulomb friction switches sign)
    let Fixture { model, table } = fx;
    let n = model.dof();
    let mut rng = Rng::new(10);
    let mut data = Data::<f64>::new(model);
    let mut tau = vec![0.0; n];
    for _ in 0..200 {
        let qb = random_q_box(model, &mut rng, 0.05);
        let qdb: Vec<Interval> = (0..n)
            .map(|_| Interval::centered(rng.uniform(-0.01, 0.01), 0.02))
            .collect();
        let nub = random_box(n, &mut rng, 2.0, 0.5);
        let t = torque_bounds(table, &qb, &qdb, &nub).unwrap();
        for _ in 0..10 {
            let q: Vec<f64> = qb.iter().map(|&b| sample(b, &mut rng)).collect();
            let mut qd: Vec<f64> = qdb.iter().map(|&b| sample(b, &mut rng)).collect();
            if rng.unit() < 0.3 {
                qd[(rng.next_u64() % n as u64) as usize] = 0.0;
            }
            let nu: Vec<f64> = nub.iter().map(|&b| sample(b, &mut rng)).collect();
            rnea(model, &mut data, &q, &qd, &nu, &mut tau);
            for i in 0..n {
                assert!(near(t[i], tau[i]), "τ[{i}] {} ∉ {:?}", tau[i], t[i]);
            }
        }
    }
}

#[test]
fn w_bound_contains_h_inverse_times_model_error() {
    let Fixture { model, table } = puma();
    let n = model.dof();
    let w = w_bound(table, model).unwrap();
    assert!(w.iter().all(|&x| x.is_finite() && x > 0.0), "{w:?}");
    let tau_me = &model.controller.model_error;
    let mut rng = Rng::new(44);
    let mut data = Data::<f64>::new(model);
    let mut hf = vec![0.0; n * n];
    for _ in 0..3000 {
        let q = random_q(model, &mut rng);
        crba(model, &mut data, &q, &mut hf);
        let hinv = DMatrix::from_row_slice(n, n, &hf).try_inverse().unwrap();
        for j in 0..n {
            let s: f64 = (0..n).map(|k| hinv[(j, k)].abs() * tau_me[k]).sum();
            assert!(s <= w[j] * (1.0 + 1e-9), "W[{j}] = {} < {s} at {q:?}", w[j]);
        }
    }
    // another model is refused
    let other =
        RobotModel::from_toml_str(&format!("{PUMA560_TOML}\n# changed\n"), "<other>").unwrap();
    assert!(w_bound(table, &other).is_err());
}

#[test]
fn table_is_tight_enough_to_be_useful() {
    // not soundness: a guard against a regression that makes the table
    // uselessly wide. A 5 mrad box inside one cell of the 9x9x3x3 grid.
    let Fixture { model, table } = puma();
    let n = model.dof();
    let q = [0.0, 0.8, -1.2, 0.3, 0.6, 0.0];
    let qb: Vec<Interval> = q.iter().map(|&x| Interval::centered(x, 0.0025)).collect();
    let qdb = vec![Interval::centered(0.3, 0.01); n];
    let nub = vec![Interval::centered(0.5, 0.05); n];
    let t = torque_bounds(table, &qb, &qdb, &nub).unwrap();
    // q2, q3 cells are 0.52 rad wide: gravity of joint 2 changes by ~20 N·m
    assert!(t[1].width() < 40.0 && t[2].width() < 25.0, "{t:?}");
}

#[test]
fn inverse_enclosure_contains_inverses_of_member_matrices() {
    use reachguard::cells::testing::enclose_inverse;
    let mut rng = Rng::new(77);
    let n = 5;
    let (mut ok, mut refused) = (0, 0);
    for _ in 0..400 {
        // a random symmetric positive-definite centre, entrywise radius r
        let a = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
        let c = &a * a.transpose() + DMatrix::identity(n, n) * rng.uniform(0.05, 2.0);
        let r = rng.uniform(0.0, 0.3);
        let iv: Vec<Interval> = (0..n * n)
            .map(|e| Interval::centered(c[(e / n, e % n)], r))
            .collect();
        let Some(x) = enclose_inverse(&iv, n) else {
            refused += 1;
            continue;
        };
        ok += 1;
        for _ in 0..20 {
            // a random symmetric member
            let mut m = c.clone();
            for i in 0..n {
                for j in i..n {
                    let d = rng.uniform(-r, r);
                    m[(i, j)] += d;
                    if i != j {
                        m[(j, i)] += d;
                    }
                }
            }
            let inv = m
                .try_inverse()
                .expect("members are invertible when the enclosure succeeds");
            for e in 0..n * n {
                let v = inv[(e / n, e % n)];
                assert!(
                    x[e].inflate(1e-9 * (1.0 + v.abs())).contains(v),
                    "H⁻¹[{e}] {v} ∉ {:?}",
                    x[e]
                );
            }
        }
    }
    assert!(ok > 100 && refused > 10, "{ok} enclosed, {refused} refused");
    // a matrix enclosure containing a singular matrix is always refused
    let iv: Vec<Interval> = (0..4)
        .map(|e| Interval::centered([1.0, 1.0, 1.0, 1.0][e], 0.01))
        .collect();
    assert!(enclose_inverse(&iv, 2).is_none());
}

#[test]
fn hard_inverses_are_bisected_or_refused_never_guessed() {
    // 2x2x1x1: no cell's H enclosure is contractive as a whole (checked
    // below), so every H⁻¹ comes from bisected pieces
    let model = RobotModel::puma560();
    let n = model.dof();
    let spec = GridSpec::parse("2x2x1x1", &model).unwrap();
    let table = CellTable::build(&model, &spec, |_, _| {}).unwrap();
    let mut rng = Rng::new(5);
    let mut data = Data::<f64>::new(&model);
    let mut hf = vec![0.0; n * n];
    for cell in 0..table.cell_count() {
        let b = table.cell_box(cell).unwrap();
        let (h, _) = reachguard::cells::testing::cell_inertia_gravity(&model, &b, &[1, 2, 3, 4]);
        assert!(reachguard::cells::testing::enclose_inverse(&h, n).is_none());
        let enc = table.cell(cell).unwrap();
        for _ in 0..500 {
            let mut q: Vec<f64> = b.iter().map(|&x| sample(x, &mut rng)).collect();
            for (x, l) in q.iter_mut().zip(&model.links) {
                *x = x.clamp(l.limits.q_min, l.limits.q_max);
            }
            crba(&model, &mut data, &q, &mut hf);
            let inv = DMatrix::from_row_slice(n, n, &hf).try_inverse().unwrap();
            for i in 0..n {
                for j in 0..n {
                    let v = inv[(i, j)];
                    assert!(
                        enc.h_inv[(i, j)]
                            .inflate(1e-9 * (1.0 + v.abs()))
                            .contains(v)
                    );
                }
            }
        }
    }
    // no rotor inertia, one cell per joint: refused with an error, not guessed
    let text = PUMA560_TOML
        .replace("motor_inertia = 200e-6", "motor_inertia = 0.0")
        .replace("motor_inertia = 33e-6", "motor_inertia = 0.0");
    let model = RobotModel::from_toml_str(&text, "<no rotors>").unwrap();
    let spec = GridSpec::parse("1x1x1x1", &model).unwrap();
    let e = CellTable::build(&model, &spec, |_, _| {}).unwrap_err();
    assert!(
        matches!(
            e,
            reachguard::cells::CellError::InverseFailed { cell: 0, .. }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("H⁻¹"), "{e}");
}
