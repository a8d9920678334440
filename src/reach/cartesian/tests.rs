//! Unit tests of the Cartesian enclosures: NaN-safe supports, the float
//! supports, centres and remainders against their interval references, reused
//! buffers, and wide inputs (`docs/maths.md` §4, §9).

use super::enclosure::max_nan_up;
use super::linearization::icross;
use super::support::idot;
use super::*;
use crate::interval::Interval;
use crate::robot::spatial::V3;
use crate::robot::{Data, RobotModel, forward_kinematics};

/// A support that is not a number is the worst case, never "far away":
/// folds over capsules and links stay NaN-safe.
#[test]
fn a_nan_support_is_infinite() {
    assert_eq!(max_nan_up(f64::NAN, 1.0), f64::INFINITY);
    assert_eq!(max_nan_up(1.0, f64::NAN), f64::INFINITY);
    assert_eq!(max_nan_up(f64::NEG_INFINITY, -2.0), -2.0);
    let link = LinkEnclosure {
        capsules: vec![
            CapsuleEnclosure {
                ends: vec![PointEnclosure {
                    center: [Interval::ZERO; 3],
                    gens: vec![],
                    remainder: 0.0,
                }],
                radius: 0.1,
            },
            CapsuleEnclosure {
                ends: vec![PointEnclosure {
                    center: [Interval::ENTIRE; 3],
                    gens: vec![],
                    remainder: 0.0,
                }],
                radius: 0.1,
            },
        ],
    };
    let h = link.support([1.0, 0.0, 0.0], 1.0);
    assert!(h == f64::INFINITY, "{h}");
    // the float support of a linearisation with an unbounded point
    let model = RobotModel::puma560();
    let geo = CartesianModel::new(&model);
    let q = vec![Interval::point(0.3); 6];
    let mut lin = Linearization::new(&model, &geo, &q);
    let e = geo.links[2].capsules[0].ends[0];
    lin.center_mr[e].1[0] = f64::INFINITY;
    assert_eq!(lin.max_support([0.0, 1.0, 0.0], 1.0), f64::INFINITY);
    lin.center_mr[e].0[1] = f64::NAN;
    assert_eq!(lin.max_support([0.0, 1.0, 0.0], 1.0), f64::INFINITY);
    // without capsules a link has no body: −∞, it cannot collide
    let none = LinkEnclosure { capsules: vec![] };
    assert_eq!(none.support([1.0, 0.0, 0.0], 1.0), f64::NEG_INFINITY);
    assert!(none.zonotope().unwrap().is_none());
}

fn xorshift(seed: &mut u64) -> f64 {
    *seed ^= *seed << 13;
    *seed ^= *seed >> 7;
    *seed ^= *seed << 17;
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

/// A random joint box of width up to `w` (rad) inside the joint limits.
fn random_box(model: &RobotModel, w: f64, seed: &mut u64) -> Vec<Interval> {
    model
        .links
        .iter()
        .map(|l| {
            let a = l.limits.q_min + xorshift(seed) * (l.limits.q_max - l.limits.q_min - w);
            Interval::new(a, a + w * xorshift(seed)).unwrap()
        })
        .collect()
}

/// The float supports agree with the interval reference to rounding
/// (both are sound bounds of the same quantity), over random boxes of the
/// PUMA and directions of many lengths.
#[test]
fn float_supports_agree_with_intervals() {
    let model = RobotModel::puma560();
    let geo = CartesianModel::new(&model);
    let mut seed = 0x51ed_2701_u64;
    for round in 0..2000 {
        let w = [0.0, 1e-6, 0.004, 0.05, 0.4][round % 5];
        let q = random_box(&model, w, &mut seed);
        let lin = Linearization::new(&model, &geo, &q);
        let s = 10f64.powf(6.0 * xorshift(&mut seed) - 3.0);
        let mut n = [0.0; 3];
        for c in &mut n {
            // zeros (axis-aligned curtains) are common
            *c = if xorshift(&mut seed) < 0.2 {
                0.0
            } else {
                s * (2.0 * xorshift(&mut seed) - 1.0)
            };
        }
        let norm =
            Interval::point(n[0]).sqr() + Interval::point(n[1]).sqr() + Interval::point(n[2]).sqr();
        let nn = norm.sqrt().hi();
        let (f, i) = (lin.max_support(n, nn), lin.max_support_intervals(n, nn));
        assert!(
            (f - i).abs() <= 1e-12 * (1.0 + i.abs()),
            "box {q:?} n {n:?}: float {f} vs intervals {i}"
        );
    }
}

/// A linearisation in reused buffers is the one in fresh buffers, bit for
/// bit, over random boxes of every width.
#[test]
fn reused_buffers_give_the_linearization_of_fresh_ones() {
    let model = RobotModel::puma560();
    let geo = CartesianModel::new(&model);
    let mut seed = 0x5eed_u64;
    let mut buffers = LinearizationBuffers::default();
    for round in 0..200 {
        let w = [0.0, 1e-4, 0.2, 1.5][round % 4];
        let q = random_box(&model, w, &mut seed);
        let fresh = Linearization::new(&model, &geo, &q);
        let reused = Linearization::with_buffers(&model, &geo, &q, buffers);
        // bit for bit, whatever the buffers held before
        let bits = |l: &Linearization<'_>| -> Vec<u64> {
            l.center_mr
                .iter()
                .flat_map(|(m, r)| m.iter().chain(r))
                .chain(&l.remainders)
                .map(|x| x.to_bits())
                .collect()
        };
        assert_eq!(bits(&reused), bits(&fresh), "round {round}");
        let n = [0.6, -0.3, 0.74];
        assert_eq!(
            reused.max_support(n, 1.0).to_bits(),
            fresh.max_support(n, 1.0).to_bits()
        );
        buffers = reused.into_buffers();
    }
}

/// The float centres and remainder radii contain the outward-rounded
/// interval evaluation of the same formulas (`F(c) x` by the interval
/// kinematics, `½ Σ_m L_m t_m` in intervals), so they bound the exact
/// values, and are as tight to rounding; over random boxes of every
/// width, including points and boxes reaching the joint limits.
#[test]
fn float_centres_and_remainders_enclose_the_interval_reference() {
    let model = RobotModel::puma560();
    let geo = CartesianModel::new(&model);
    let mut data = Data::<Interval>::new(&model);
    let mut seed = 0xc0ffee_u64;
    for round in 0..3000 {
        let w = [0.0, 1e-9, 1e-4, 0.01, 0.2, 1.5][round % 6];
        let q = random_box(&model, w, &mut seed);
        let lin = Linearization::new(&model, &geo, &q);
        let (c, r): (Vec<Interval>, Vec<f64>) = q
            .iter()
            .map(|x| (Interval::point(x.mid()), x.rad()))
            .unzip();
        let frames = forward_kinematics(&model, &mut data, &c).to_vec();
        let mut t = Vec::new();
        let mut prefix = Interval::ZERO;
        for &ri in &r {
            let rm = Interval::point(ri);
            t.push(rm * (rm + prefix * Interval::point(2.0)));
            prefix += rm;
        }
        for (e, p) in geo.points.iter().enumerate() {
            let Some(k) = p.link else { continue };
            let f = &frames[k];
            let reference = if p.x == [0.0; 3] {
                f.pos
            } else {
                f.apply(p.x.map(Interval::point))
            };
            let (m, rad) = lin.center_mr[e];
            for a in 0..3 {
                let (lo, hi) = (reference[a].lo(), reference[a].hi());
                assert!(
                    m[a] - rad[a] <= lo && hi <= m[a] + rad[a],
                    "point {e} axis {a}: {m:?} ± {rad:?} misses {:?}",
                    reference[a]
                );
                assert!(
                    rad[a] <= reference[a].rad() + 1e-13 * (1.0 + m[a].abs()),
                    "point {e} axis {a}: radius {} vs interval {}",
                    rad[a],
                    reference[a].rad()
                );
            }
            let mut rho = Interval::ZERO;
            for m in 0..=k {
                rho += Interval::point(p.dist[m]) * t[m];
            }
            let exact = (rho * Interval::point(0.5)).hi();
            let got = lin.remainders[e];
            assert!(
                exact <= got && got <= exact * (1.0 + 1e-12) + 1e-150,
                "point {e}: remainder {got} vs interval {exact}"
            );
        }
    }
}

/// With every centre and axis widened to intervals of radius up to 1 mm
/// (so that the radius terms `B_i` matter), the float support bounds the
/// exact value of `nᵀp + Σ r_i |(n × z_i)·(p − o_i)| + ρ|n|` at random
/// members and corners (evaluated in interval arithmetic at the member).
#[test]
fn float_supports_bound_wide_inputs() {
    let model = RobotModel::puma560();
    let geo = CartesianModel::new(&model);
    let mut seed = 0x0dd_ba11_u64;
    for _ in 0..300 {
        let q: Vec<Interval> = model
            .links
            .iter()
            .map(|l| {
                let a =
                    l.limits.q_min + xorshift(&mut seed) * (l.limits.q_max - l.limits.q_min - 0.1);
                Interval::new(a, a + 0.1 * xorshift(&mut seed)).unwrap()
            })
            .collect();
        let mut lin = Linearization::new(&model, &geo, &q);
        for (_, rad) in lin.center_mr.iter_mut() {
            for r in rad.iter_mut() {
                *r += 1e-3 * xorshift(&mut seed);
            }
        }
        for a in lin.axes_mr[..model.dof()].iter_mut() {
            for r in a.z_rad.iter_mut().chain(a.o_rad.iter_mut()) {
                *r += 1e-3 * xorshift(&mut seed);
            }
        }
        let n = [
            2.0 * xorshift(&mut seed) - 1.0,
            if xorshift(&mut seed) < 0.3 {
                0.0
            } else {
                2.0 * xorshift(&mut seed) - 1.0
            },
            2.0 * xorshift(&mut seed) - 1.0,
        ];
        let nn = 2.0;
        let pick = |x: Interval, seed: &mut u64| -> f64 {
            match (xorshift(seed) * 3.0) as u32 {
                0 => x.lo(),
                1 => x.hi(),
                _ => (x.lo() + xorshift(seed) * (x.hi() - x.lo())).clamp(x.lo(), x.hi()),
            }
        };
        for _ in 0..20 {
            let axes: Vec<(V3<Interval>, V3<Interval>)> = (0..model.dof())
                .map(|i| lin.axis(i))
                .map(|(z, o)| {
                    (
                        z.map(|x| Interval::point(pick(x, &mut seed))),
                        o.map(|x| Interval::point(pick(x, &mut seed))),
                    )
                })
                .collect();
            for caps in &geo.links {
                for c in &caps.capsules {
                    for &e in &c.ends {
                        let p = lin.center(e).map(|x| Interval::point(pick(x, &mut seed)));
                        let ni = n.map(Interval::point);
                        let mut h = idot(&ni, &p);
                        if let Some(k) = lin.owner(e) {
                            for i in 0..=k {
                                let (z, o) = axes[i];
                                let d = [p[0] - o[0], p[1] - o[1], p[2] - o[2]];
                                let lever = idot(&icross(ni, z), &d);
                                h += Interval::point(lever.mag()) * Interval::point(lin.r[i]);
                            }
                        }
                        h += Interval::point(lin.remainders[e]) * Interval::point(nn);
                        let f = lin.point_support(e, n, nn);
                        assert!(
                            h.hi() <= f,
                            "point {e}: member value {} > float support {f}",
                            h.hi()
                        );
                    }
                }
            }
        }
    }
}
