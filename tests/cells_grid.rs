//! Cell table: the link-frame sweep against the robot module, dependent-joint
//! detection, grid specs, lookup errors and the `precompute` command.

mod common;

use common::{Rng, random_q};
use reachguard::cells::testing::{sweep_derivatives_f64, sweep_f64};
use reachguard::cells::{
    CellError, CellTable, GridSpec, Invariance, JointDependence, direct_torque_bounds,
    torque_bounds,
};
use reachguard::interval::Interval;
use reachguard::robot::{Data, PUMA560_TOML, RobotModel, crba, gravity_torque};
use reachguard::scalar::Dual;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
}

fn model_from(text: &str) -> RobotModel {
    RobotModel::from_toml_str(text, "<test>").expect("valid robot file")
}

#[test]
fn sweep_matches_crba_and_gravity_of_the_robot_module() {
    let model = RobotModel::puma560();
    let n = model.dof();
    let mut rng = Rng::new(11);
    let mut data = Data::<f64>::new(&model);
    let (mut h0, mut g0) = (vec![0.0; n * n], vec![0.0; n]);
    for _ in 0..500 {
        let q = random_q(&model, &mut rng);
        let (h, g) = sweep_f64(&model, &q);
        crba(&model, &mut data, &q, &mut h0);
        gravity_torque(&model, &mut data, &q, &mut g0);
        for e in 0..n * n {
            assert!(
                close(h[e], h0[e], 1e-12),
                "H[{e}] at {q:?}: {} vs {}",
                h[e],
                h0[e]
            );
        }
        for i in 0..n {
            assert!(
                close(g[i], g0[i], 1e-12),
                "g[{i}] at {q:?}: {} vs {}",
                g[i],
                g0[i]
            );
        }
    }
}

#[test]
fn sweep_derivatives_match_dual_numbers() {
    let model = RobotModel::puma560();
    let n = model.dof();
    let mut rng = Rng::new(12);
    let mut dd = Data::<Dual<f64>>::new(&model);
    let dirs: Vec<usize> = (0..n).collect();
    for _ in 0..100 {
        let q = random_q(&model, &mut rng);
        let (_, _, dh, dg) = sweep_derivatives_f64(&model, &q, &dirs);
        for k in 0..n {
            let qk: Vec<Dual<f64>> = (0..n)
                .map(|i| {
                    if i == k {
                        Dual::var(q[i])
                    } else {
                        Dual::constant(q[i])
                    }
                })
                .collect();
            let mut hk = vec![Dual::constant(0.0); n * n];
            let mut gk = vec![Dual::constant(0.0); n];
            crba(&model, &mut dd, &qk, &mut hk);
            gravity_torque(&model, &mut dd, &qk, &mut gk);
            for e in 0..n * n {
                assert!(close(dh[k * n * n + e], hk[e].du, 1e-11), "dH/dq{k}[{e}]");
            }
            for i in 0..n {
                assert!(close(dg[k * n + i], gk[i].du, 1e-11), "dg/dq{k}[{i}]");
            }
        }
    }
}

#[test]
fn puma_depends_on_q2_to_q5_only() {
    let model = RobotModel::puma560();
    let dep = JointDependence::analyse(&model);
    assert_eq!(dep.dependent_joints(), vec![1, 2, 3, 4]);
    assert_eq!(dep.gridded_joints(), vec![1, 2, 3, 4]);
    assert_eq!(
        dep.joints[0].invariance,
        Some(Invariance::BaseJointAlongGravity)
    );
    assert_eq!(dep.joints[5].invariance, Some(Invariance::SymmetricTail));
    for j in 1..5 {
        assert!(
            dep.joints[j].inertia_varies && dep.joints[j].gravity_varies,
            "q{}",
            j + 1
        );
    }
}

#[test]
fn tilted_gravity_makes_q1_matter() {
    let text = PUMA560_TOML.replace("gravity = [0.0, 0.0, -9.81]", "gravity = [0.5, 0.0, -9.8]");
    let dep = JointDependence::analyse(&model_from(&text));
    assert!(dep.joints[0].gravity_varies && !dep.joints[0].inertia_varies);
    assert_eq!(dep.joints[0].invariance, None);
    assert_eq!(dep.dependent_joints(), vec![0, 1, 2, 3, 4]);
}

#[test]
fn asymmetric_flange_makes_q6_matter() {
    let text = PUMA560_TOML.replace("com = [0.0, 0.0, 0.032]", "com = [0.01, 0.0, 0.032]");
    let dep = JointDependence::analyse(&model_from(&text));
    assert!(dep.joints[5].varies());
    assert_eq!(dep.joints[5].invariance, None);
    assert_eq!(dep.gridded_joints(), vec![1, 2, 3, 4, 5]);
    // an inertia asymmetry alone is detected too
    let text = PUMA560_TOML.replace(
        "inertia = [0.15e-3, 0.15e-3, 0.04e-3]",
        "inertia = [0.15e-3, 0.25e-3, 0.04e-3]",
    );
    let dep = JointDependence::analyse(&model_from(&text));
    assert!(dep.joints[5].inertia_varies && dep.joints[5].invariance.is_none());
}

#[test]
fn presets_and_spec_forms() {
    let model = RobotModel::puma560();
    let paper = GridSpec::parse("paper", &model).unwrap();
    assert_eq!(paper.total_cells(), 11025);
    assert_eq!(paper.to_string(), "q2=21,q3=21,q4=5,q5=5");
    assert_eq!(GridSpec::parse("21x21x5x5", &model).unwrap(), paper);
    assert_eq!(
        GridSpec::parse("q2=21,q3=21,q4=5,q5=5", &model).unwrap(),
        paper
    );
    let default = GridSpec::parse("default", &model).unwrap();
    assert!(default.total_cells() > paper.total_cells());
    assert_eq!(default.counts()[0], 0);
    assert_eq!(default.counts()[5], 0);
    // explicit cells for a proven-invariant joint are allowed (sound, just finer)
    assert_eq!(
        GridSpec::parse("q1=2,q2=3,q3=3,q4=1,q5=1", &model)
            .unwrap()
            .total_cells(),
        18
    );
}

#[test]
fn bad_specs_are_refused_with_reasons() {
    let model = RobotModel::puma560();
    for (text, needle) in [
        ("21x21x5", "expected 4 counts"),
        ("21x21x5xfive", "not a cell count"),
        ("0x21x5x5", "at least one cell"),
        ("q2=21,q3=21,q4=5", "q5"),
        ("q9=3", "not a joint name"),
        ("q2=3,q2=4,q3=1,q4=1,q5=1", "twice"),
        ("coarse", "expected 4 counts"),
    ] {
        let err = GridSpec::parse(text, &model).expect_err(text);
        let msg = err.to_string();
        assert!(msg.contains(needle), "{text}: {msg}");
    }
    let err = GridSpec::parse("100000x100000x5x5", &model).unwrap_err();
    assert!(matches!(err, CellError::TooManyCells { .. }), "{err}");
}

#[test]
fn out_of_grid_names_the_joint_and_limit() {
    let model = RobotModel::puma560();
    let spec = GridSpec::parse("3x3x1x1", &model).unwrap();
    let table = CellTable::build(&model, &spec, |_, _| {}).unwrap();
    let n = model.dof();
    let inside: Vec<Interval> = model
        .links
        .iter()
        .map(|l| Interval::point(0.5 * (l.limits.q_min + l.limits.q_max)))
        .collect();
    let zeros = vec![Interval::ZERO; n];
    assert!(table.lookup(&inside).is_ok());
    for j in 0..n {
        let l = &model.links[j].limits;
        let mut q = inside.clone();
        q[j] = Interval::new(l.q_max - 0.1, l.q_max + 0.01).unwrap();
        let err = table.lookup(&q).unwrap_err();
        assert_eq!(
            err,
            CellError::OutOfGrid {
                joint: j,
                value: l.q_max + 0.01,
                limit: l.q_max
            }
        );
        assert!(err.to_string().contains(&format!("q{}", j + 1)), "{err}");
        q[j] = Interval::new(l.q_min - 1e-9, l.q_min).unwrap();
        assert!(matches!(
            torque_bounds(&table, &q, &zeros, &zeros),
            Err(CellError::OutOfGrid { joint, limit, .. }) if joint == j && limit == l.q_min
        ));
        let mut data = Data::<Interval>::new(&model);
        assert!(matches!(
            direct_torque_bounds(&model, &mut data, &q, &zeros, &zeros),
            Err(CellError::OutOfGrid { joint, .. }) if joint == j
        ));
        // exactly on the limits is inside
        q[j] = Interval::new(l.q_min, l.q_max).unwrap();
        assert!(table.lookup(&q).is_ok());
    }
    assert!(matches!(
        table.lookup(&inside[..5]),
        Err(CellError::WrongLength {
            expected: 6,
            found: 5,
            ..
        })
    ));
    assert!(matches!(
        torque_bounds(&table, &inside, &zeros[..3], &zeros),
        Err(CellError::WrongLength { found: 3, .. })
    ));
}

#[test]
fn cells_tile_the_limits_without_gaps() {
    let model = RobotModel::puma560();
    let spec = GridSpec::parse("7x5x3x2", &model).unwrap();
    let table = CellTable::build(&model, &spec, |_, _| {}).unwrap();
    let dims = [7usize, 5, 3, 2];
    let gridded = [1usize, 2, 3, 4];
    let stride = |s: usize| dims[s + 1..].iter().product::<usize>();
    for (s, &j) in gridded.iter().enumerate() {
        let l = &model.links[j].limits;
        let b = |i: usize| table.cell_box(i * stride(s)).unwrap()[j];
        assert!(b(0).lo() <= l.q_min && b(dims[s] - 1).hi() >= l.q_max);
        for i in 0..dims[s] - 1 {
            assert!(
                b(i).hi() >= b(i + 1).lo(),
                "gap between cells {i} and {} of q{}",
                i + 1,
                j + 1
            );
        }
    }
    assert!(table.cell_box(table.cell_count()).is_none());
    let mut rng = Rng::new(3);
    for _ in 0..200 {
        let q = random_q(&model, &mut rng);
        let point: Vec<Interval> = q.iter().map(|&v| Interval::point(v)).collect();
        let e = table.lookup(&point).unwrap();
        assert!(
            e.cells == 1 || e.cells == 2,
            "a point touches one cell (two on an edge)"
        );
    }
}

#[test]
fn progress_reaches_the_total() {
    let model = RobotModel::puma560();
    let spec = GridSpec::parse("4x4x2x2", &model).unwrap();
    let last = std::sync::Mutex::new((0usize, 0usize));
    let calls = std::sync::atomic::AtomicUsize::new(0);
    CellTable::build(&model, &spec, |d, t| {
        calls.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let mut l = last.lock().unwrap();
        if d > l.0 {
            *l = (d, t);
        }
    })
    .unwrap();
    assert_eq!(*last.lock().unwrap(), (64, 64));
    assert!(calls.load(std::sync::atomic::Ordering::Relaxed) >= 1);
}

#[test]
fn precompute_command_writes_a_loadable_table() {
    let dir = std::env::temp_dir().join(format!("reachguard-cells-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("table.bin");
    let result = std::process::Command::new(env!("CARGO_BIN_EXE_reachguard"))
        .args(["precompute", "--grid", "3x3x2x2", "--out"])
        .arg(&out)
        .output()
        .expect("run reachguard");
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let stdout = String::from_utf8_lossy(&result.stdout);
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    assert!(
        stdout.contains("cells=36") && stdout.contains("seconds=") && stdout.contains("bytes="),
        "{stdout}"
    );
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(stderr.contains("36/36"), "{stderr}");
    let table = CellTable::load(&out, &RobotModel::puma560()).unwrap();
    assert_eq!(table.cell_count(), 36);
    let bad = std::process::Command::new(env!("CARGO_BIN_EXE_reachguard"))
        .args(["precompute", "--grid", "3x3", "--out"])
        .arg(dir.join("never.bin"))
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--grid"));
    assert!(!dir.join("never.bin").exists());
    std::fs::remove_dir_all(&dir).ok();
}

/// The paper grid (11025 cells): builds in ≤ 5 s on two cores and holds
/// ≤ 64 MiB. Timing-sensitive, so not part of the default run:
/// `cargo test --release --test cells_grid -- --ignored`.
#[test]
#[ignore]
fn paper_grid_builds_within_five_seconds() {
    let model = RobotModel::puma560();
    let spec = GridSpec::parse("paper", &model).unwrap();
    let start = std::time::Instant::now();
    let table = CellTable::build(&model, &spec, |_, _| {}).unwrap();
    let secs = start.elapsed().as_secs_f64();
    assert_eq!(table.cell_count(), 11025);
    assert!(
        table.memory_bytes() <= 64 << 20,
        "{} bytes",
        table.memory_bytes()
    );
    assert!(secs <= 5.0, "paper grid took {secs:.2} s");
}
