//! The Cartesian mapping (paper eq. 6): for random joint boxes inside the
//! PUMA 560's limits, every point of every capsule of every link body at
//! every sampled configuration lies inside the link enclosure — along random
//! directions (support function) and in the capsule's zonotope (exact point
//! containment).

mod common;

use common::Rng;
use nalgebra::Vector3;
use reachguard::interval::Interval;
use reachguard::reach::{CartesianModel, Linearization, link_enclosures};
use reachguard::robot::{Data, RobotModel, forward_kinematics};

fn random_box(model: &RobotModel, rng: &mut Rng, w: f64) -> Vec<Interval> {
    model
        .links
        .iter()
        .map(|l| {
            let width = rng.uniform(0.0, w);
            let a = rng.uniform(l.limits.q_min, l.limits.q_max - width);
            Interval::new(a, a + width).unwrap()
        })
        .collect()
}

fn unit_dir(rng: &mut Rng) -> [f64; 3] {
    loop {
        let v = [
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
        ];
        let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if n > 0.1 {
            return [v[0] / n, v[1] / n, v[2] / n];
        }
    }
}

#[test]
fn link_bodies_stay_inside_their_enclosures() {
    let model = RobotModel::puma560();
    let geo = CartesianModel::new(&model);
    let mut pdata = Data::<f64>::new(&model);
    let mut rng = Rng::new(11);
    for round in 0..90 {
        let w = [0.002, 0.02, 0.2][round % 3];
        let qb = random_box(&model, &mut rng, w);
        let enc = link_enclosures(&model, &geo, &qb);
        let zonos: Vec<Vec<_>> = enc
            .iter()
            .map(|e| e.capsules.iter().map(|c| c.zonotope().unwrap()).collect())
            .collect();
        let dirs: Vec<[f64; 3]> = (0..8).map(|_| unit_dir(&mut rng)).collect();
        let sup: Vec<Vec<f64>> = enc
            .iter()
            .map(|e| dirs.iter().map(|&n| e.support(n, 1.0)).collect())
            .collect();
        // the whole robot's support as the curtain test computes it (float
        // sums with one widening), along scaled directions too
        let lin = Linearization::new(&model, &geo, &qb);
        let scale = [1.0, 0.37, 2.5, 1e-3, 40.0, 1.0, 1.0, 1.0];
        let robot: Vec<f64> = dirs
            .iter()
            .zip(scale)
            .map(|(n, s)| lin.max_support(n.map(|x| x * s), s))
            .collect();
        for _ in 0..30 {
            let q: Vec<f64> = qb
                .iter()
                .map(|i| (i.lo() + rng.unit() * (i.hi() - i.lo())).clamp(i.lo(), i.hi()))
                .collect();
            let frames = forward_kinematics(&model, &mut pdata, &q).to_vec();
            for (k, link) in model.links.iter().enumerate() {
                for (ci, cap) in link.collision.iter().enumerate() {
                    let (a, b, rad) = (cap.a, cap.b, cap.radius);
                    let s = rng.unit();
                    let x = [
                        a[0] + s * (b[0] - a[0]),
                        a[1] + s * (b[1] - a[1]),
                        a[2] + s * (b[2] - a[2]),
                    ];
                    let p = frames[k].apply(x);
                    // a point of the capsule surface: segment point + radius·u
                    let u = unit_dir(&mut rng);
                    let ps = [p[0] + rad * u[0], p[1] + rad * u[1], p[2] + rad * u[2]];
                    for (d, n) in dirs.iter().enumerate() {
                        let v = n[0] * ps[0] + n[1] * ps[1] + n[2] * ps[2];
                        assert!(
                            v <= sup[k][d] + 1e-12,
                            "link {k} box {qb:?}: {v} > {}",
                            sup[k][d]
                        );
                        let sv = v * scale[d];
                        assert!(
                            sv <= robot[d] + 1e-12 * scale[d],
                            "robot support, link {k} box {qb:?}: {sv} > {}",
                            robot[d]
                        );
                    }
                    let c = zonos[k][ci].contains_point(&Vector3::new(ps[0], ps[1], ps[2]));
                    assert!(
                        c.may_contain(),
                        "link {k} capsule {ci}: point {ps:?} outside its zonotope ({c:?})"
                    );
                    // and in the link's zonotope (all its capsules enclosed together)
                    let all = enc[k].zonotope().unwrap().expect("the link has capsules");
                    assert!(
                        all.contains_point(&Vector3::new(ps[0], ps[1], ps[2]))
                            .may_contain()
                    );
                }
            }
        }
    }
}

#[test]
fn enclosures_are_tight_for_small_boxes() {
    // the support exceeds the sampled maximum by second-order terms only
    let model = RobotModel::puma560();
    let geo = CartesianModel::new(&model);
    let mut pdata = Data::<f64>::new(&model);
    let mut rng = Rng::new(12);
    for _ in 0..50 {
        let qb = random_box(&model, &mut rng, 0.004);
        let enc = link_enclosures(&model, &geo, &qb);
        let n = unit_dir(&mut rng);
        // the flange tip (link 6, second end): sampled max over the box corners
        let k = 5;
        let x = model.links[k].collision[0].b;
        let mut best = f64::NEG_INFINITY;
        for corner in 0..64u32 {
            let q: Vec<f64> = qb
                .iter()
                .enumerate()
                .map(|(j, i)| {
                    if corner & (1 << j) != 0 {
                        i.hi()
                    } else {
                        i.lo()
                    }
                })
                .collect();
            let p = forward_kinematics(&model, &mut pdata, &q)[k].apply(x);
            best = best.max(n[0] * p[0] + n[1] * p[1] + n[2] * p[2]);
        }
        let h = enc[k].capsules[0].ends[1].support(n, 1.0);
        assert!(h >= best - 1e-12);
        assert!(
            h - best < 2e-4,
            "support {h} vs sampled {best}: slack {}",
            h - best
        );
    }
}
