//! The PUMA 560's collision volumes enclose the physical links: every link's
//! centre of mass and every published outline point
//! (`tests/data/puma560_outline.toml`, sources cited there) lies inside the
//! robot file's capsules of its link; and the obstacle case that the DH-line
//! capsules got wrong (issue #9, item 3) is now refused.

mod common;

use reachguard::robot::{Capsule, Data, PUMA560_TOML, RobotModel, forward_kinematics};
use reachguard::trajectory::{Piece, Trajectory};
use reachguard::verify::{
    Candidate, Human, LightCurtain, MeasuredState, Options, VerifierConfig, VerifyRequest,
};

/// Distance from `p` to the segment `a–b`.
fn segment_distance(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab: [f64; 3] = std::array::from_fn(|i| b[i] - a[i]);
    let ap: [f64; 3] = std::array::from_fn(|i| p[i] - a[i]);
    let len2: f64 = ab.iter().map(|x| x * x).sum();
    let s = if len2 == 0.0 {
        0.0
    } else {
        (ap.iter().zip(&ab).map(|(x, y)| x * y).sum::<f64>() / len2).clamp(0.0, 1.0)
    };
    (0..3)
        .map(|i| (p[i] - a[i] - s * ab[i]).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// How far inside the union of `caps` the point `p` lies (negative: outside), m.
fn depth(caps: &[Capsule], p: [f64; 3]) -> f64 {
    caps.iter()
        .map(|c| c.radius - segment_distance(p, c.a, c.b))
        .fold(f64::NEG_INFINITY, f64::max)
}

#[derive(serde::Deserialize)]
struct Outline {
    link: Vec<OutlineLink>,
}

#[derive(serde::Deserialize)]
struct OutlineLink {
    name: String,
    points: Vec<[f64; 3]>,
}

#[test]
fn centres_of_mass_lie_inside_their_links() {
    let m = RobotModel::puma560();
    for (k, l) in m.links.iter().enumerate() {
        if l.mass == 0.0 {
            continue;
        }
        let d = depth(&l.collision, l.com);
        // at least 1 cm inside: the casting is around its centre of mass
        assert!(
            d >= 0.01,
            "link {k} ({}): centre of mass {:?} only {d} m inside",
            l.name,
            l.com
        );
    }
    // link 2's centre of mass is 0.23 m beside the DH line o1–o2: the old
    // capsule on that line (radius 0.12 m) did not hold it
    let l2 = &m.links[1];
    let dh_line = Capsule {
        a: [-0.4318, 0.0, 0.0],
        b: [0.0; 3],
        radius: 0.12,
    };
    assert!(depth(&[dh_line], l2.com) < -0.1);
}

#[test]
fn published_outline_points_lie_inside_their_links() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/puma560_outline.toml"
    ))
    .unwrap();
    let outline: Outline = toml::from_str(&text).unwrap();
    let m = RobotModel::puma560();
    assert_eq!(outline.link.len(), m.dof());
    let mut checked = 0;
    for (k, (o, l)) in outline.link.iter().zip(&m.links).enumerate() {
        assert_eq!(o.name, l.name);
        assert!(!o.points.is_empty(), "link {k}");
        for &p in &o.points {
            let d = depth(&l.collision, p);
            // the capsules add a margin of at least 1.4 cm
            assert!(
                d >= 0.013,
                "link {k} ({}): outline point {p:?} is {d} m inside",
                l.name
            );
            checked += 1;
        }
    }
    assert!(checked >= 150, "{checked} points");
}

/// The reach of the capsules matches the published envelope: with the arm
/// stretched out (q3 = −π/2), the flange face is 0.92 m along the arm
/// (Unimation Bulletin 22-523) and inside the flange capsule.
#[test]
fn the_stretched_arm_reaches_the_published_flange() {
    let m = RobotModel::puma560();
    let mut data = Data::<f64>::new(&m);
    let q = [0.0, 0.0, -std::f64::consts::FRAC_PI_2, 0.0, 0.0, 0.0];
    let frames = forward_kinematics(&m, &mut data, &q).to_vec();
    let wrist = frames[3].pos;
    assert!((wrist[0] - 0.8636).abs() < 1e-3, "{wrist:?}");
    let face = frames[5].apply([0.0, 0.0, 0.0559]);
    assert!((face[0] - 0.9195).abs() < 2e-3, "{face:?}");
    assert!(depth(&m.links[5].collision, [0.0, 0.0, 0.0559]) > 0.03);
}

/// Issue #9, item 3, within the floors: the pose at rest, a curtain
/// `x = 0.78 m` (`n = x`), 2 m/s, 50 ms. The upper arm reaches beyond
/// `x = 0.3 m`, which the human set passes before the robot can be proven
/// stationary: no verdict is safe whose human set reaches a point of the
/// upper arm (its centre of mass or a published outline point) before its
/// stationary time. With the old capsule on the DH line the same request was
/// verified safe.
#[test]
fn the_upper_arm_beside_the_dh_line_is_not_ignored() {
    let q = [1.813, 0.091, -0.633, 0.21, -0.014, -0.05];
    let rest = |t: f64| Trajectory::single(Piece::constant(t, &q).unwrap());
    let req = VerifyRequest {
        state: MeasuredState::new(q.to_vec(), vec![0.0; 6]),
        state_uncertainty: None,
        committed: rest(0.1),
        candidates: vec![
            Candidate::follow("follow", rest(0.1)),
            Candidate::stop("stop"),
        ],
        human: Human {
            light_curtains: vec![LightCurtain {
                normal: [1.0, 0.0, 0.0],
                offset: 0.78,
                since_interrupted: None,
            }],
            v_max: Some(2.0),
            response_time: Some(0.05),
        },
        options: Options {
            include_sets: false,
        },
    };
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/puma560_outline.toml"
    ))
    .unwrap();
    let outline: Outline = toml::from_str(&text).unwrap();
    let model = RobotModel::puma560();
    let mut data = Data::<f64>::new(&model);
    let frame2 = forward_kinematics(&model, &mut data, &q)[1];
    let mut arm: Vec<[f64; 3]> = outline.link[1]
        .points
        .iter()
        .map(|&p| frame2.apply(p))
        .collect();
    arm.push(frame2.apply(model.links[1].com));
    let reach_x = arm.iter().map(|p| p[0]).fold(f64::NEG_INFINITY, f64::max);
    assert!(reach_x > 0.3, "the upper arm reaches x = {reach_x}");

    let v = common::puma_verifier(VerifierConfig::default());
    let resp = v.verify(&req).unwrap();
    for verdict in &resp.verdicts {
        if !verdict.safe {
            assert_eq!(
                verdict.reason,
                reachguard::verify::Reason::Collision,
                "{verdict:?}"
            );
            continue;
        }
        // a safe verdict: the human set (x ≥ 0.78 − 2 (0.05 + t)) must not
        // reach the arm before the stationary time
        let t = verdict.stationary_time.unwrap();
        let boundary = 0.78 - 2.0 * (0.05 + t);
        assert!(
            boundary > reach_x,
            "{}: safe, yet the human reaches x = {boundary} < {reach_x} by t = {t}",
            verdict.name
        );
    }
    assert!(
        !resp.verdicts[0].safe,
        "follow: the set passes the arm by t = 0.22 s: {resp:?}"
    );

    // the old geometry: every link a capsule on its DH line
    let old = old_dh_line_geometry();
    let (_, table) = common::puma_table();
    let inertia = reachguard::verify::DynamicsBounds::from_table(&table, &model).unwrap();
    let engine = reachguard::cells::TorqueEngine::table(table, &model).unwrap();
    let v_old = reachguard::verify::Verifier::new(
        std::sync::Arc::new(old),
        &inertia,
        engine,
        VerifierConfig::default(),
    )
    .unwrap();
    let resp = v_old.verify(&req).unwrap();
    assert!(
        resp.verdicts.iter().any(|v| v.safe),
        "the DH-line capsules said safe (the bug this guards): {resp:?}"
    );
}

/// The PUMA with the collision geometry of before issue #9: each link a
/// capsule from the previous frame's origin to its own.
fn old_dh_line_geometry() -> RobotModel {
    let mut m = RobotModel::from_toml_str(PUMA560_TOML, "<old geometry>").unwrap();
    let radii = [0.15, 0.12, 0.10, 0.08, 0.07, 0.06];
    for (l, r) in m.links.iter_mut().zip(radii) {
        let back = l.dh.pstar_point.unwrap().map(|x| -x);
        l.collision = vec![Capsule {
            a: back,
            b: [0.0; 3],
            radius: r,
        }];
    }
    m
}
