//! Unit tests of the error-dynamics sets: the sets against RK4 simulations
//! of the continuous and the held law (four clocks), the float supports
//! against exact and interval references, phases, pulses, gains and blocks
//! (`docs/maths.md` §2–3, §9).

use super::forms::SupportForm;
use super::input::InputTable;
use super::*;

/// Simulates one joint's error system (RK4, 25 µs) with a disturbance
/// `u(t)`: continuous (`ts = 0`, `ë = −kᵀx − u`) or sampled every `ts`
/// with the feedback held (`ë = −kᵀx(s_i) − u`). Returns samples
/// `(t, e, ė, feedback)`.
fn simulate(
    j: &JointErrorReach,
    ts: f64,
    x0: [f64; 3],
    u: impl Fn(f64) -> f64,
    t_end: f64,
) -> Vec<(f64, f64, f64, f64)> {
    let h: f64 = 2.5e-5;
    let fb = |x: &[f64; 3]| j.ki * x[0] + j.kp * x[1] + j.kv * x[2];
    let mut x = x0;
    let mut held = fb(&x);
    let mut next_sample = ts;
    let mut t = 0.0;
    let mut out = vec![(0.0, x[1], x[2], fb(&x))];
    while t < t_end - 1e-12 {
        let step = if ts > 0.0 { h.min(next_sample - t) } else { h };
        let law = |x: &[f64; 3]| if ts > 0.0 { held } else { fb(x) };
        let f = |s: f64, x: [f64; 3]| -> [f64; 3] { [x[1], x[2], -law(&x) - u(s)] };
        let add =
            |a: [f64; 3], b: [f64; 3], s: f64| [a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]];
        // stages inside the step (the input may switch at its ends)
        let (ta, tb) = (t + step * 1e-9, t + step * (1.0 - 1e-9));
        let k1 = f(ta, x);
        let k2 = f(t + step / 2.0, add(x, k1, step / 2.0));
        let k3 = f(t + step / 2.0, add(x, k2, step / 2.0));
        let k4 = f(tb, add(x, k3, step));
        for i in 0..3 {
            x[i] += step / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        t += step;
        if ts > 0.0 && t >= next_sample - 1e-12 {
            held = fb(&x);
            next_sample += ts;
        }
        out.push((t, x[1], x[2], fb(&x)));
    }
    out
}

/// The full bounds of every interval: homogeneous part plus the input
/// part for the phased bound `w`.
fn bounds(
    j: &JointErrorReach,
    init: &InitialError,
    w: &InputPhases,
    steps: usize,
) -> Vec<ErrorInterval> {
    let mut hom = vec![ErrorInterval::ZERO; steps];
    j.homogeneous(init, 0, &mut hom);
    hom.iter()
        .enumerate()
        .map(|(k, h)| h.inflate(std::array::from_fn(|d| j.input(k, d, w))))
        .collect()
}

/// Every sample lies in the bounds of the intervals holding its time
/// (both, at a grid point).
fn assert_inside(b: &[ErrorInterval], dt: f64, samples: &[(f64, f64, f64, f64)], what: &str) {
    let slack = 1e-9; // the RK4 reference is not exact
    for &(t, e, ed, fb) in samples {
        let k = ((t / dt) as usize).min(b.len() - 1);
        let mut ks = vec![k];
        if k > 0 && (t - k as f64 * dt).abs() < 1e-12 {
            ks.push(k - 1);
        }
        let ok = ks.iter().any(|&k| {
            b[k].e.inflate(slack).contains(e)
                && b[k].ed.inflate(slack).contains(ed)
                && b[k].feedback.inflate(slack).contains(fb)
        });
        assert!(
            ok,
            "{what}: t={t}: (e, ė, fb) = ({e}, {ed}, {fb}) ∉ {:?}",
            b[k]
        );
    }
}

/// Disturbances up to `w`: zero, constant ±W, switching, bang-bang.
fn disturbances(w: f64) -> Vec<Box<dyn Fn(f64) -> f64>> {
    vec![
        Box::new(|_| 0.0),
        Box::new(move |_| w),
        Box::new(move |_| -w),
        Box::new(move |t| if (t / 0.0013) as i64 % 2 == 0 { w } else { -w }),
        Box::new(move |t| if t < 0.05 { -w } else { w }),
    ]
}

fn check(reach: &ErrorReach, x0c: [f64; 3], r: [f64; 3], w_max: f64) {
    let j = &reach.joints[0];
    let init = InitialError {
        center: x0c.map(Interval::point),
        radius: r,
    };
    let b = bounds(j, &init, &InputPhases::constant(w_max), reach.steps);
    let t_end = reach.dt * reach.steps as f64;
    for sx in [-1.0, 1.0] {
        for sy in [-1.0, 1.0] {
            for u in disturbances(w_max) {
                let x0 = [x0c[0], x0c[1] + sx * r[1], x0c[2] + sy * r[2]];
                let samples = simulate(j, reach.sample_time, x0, &u, t_end);
                assert_inside(&b, reach.dt, &samples, "sets");
            }
        }
    }
    // and the bounds are not absurdly loose: the width of e after 0.2 s
    let k = (0.2 / reach.dt) as usize;
    assert!(b[k].e.width() < 0.1, "{:?}", b[k].e);
}

/// The clocks tried: continuous, samples on the grid, finer, coarser.
const CLOCKS: [(f64, f64); 4] = [(4e-3, 0.0), (4e-3, 4e-3), (4e-3, 1e-3), (1e-3, 4e-3)];

/// The sign of the exact sum of `terms` (Shewchuk's grow-expansion with
/// TwoSum: exact barring overflow).
fn exact_sign(terms: &[f64]) -> f64 {
    let mut e: Vec<f64> = Vec::new();
    for &x in terms {
        let mut q = x;
        let mut h = Vec::with_capacity(e.len() + 1);
        for &ei in &e {
            let s = q + ei;
            let bb = s - q;
            let err = (q - (s - bb)) + (ei - bb);
            if err != 0.0 {
                h.push(err);
            }
            q = s;
        }
        h.push(q);
        e = h;
    }
    e.iter()
        .rev()
        .find(|x| **x != 0.0)
        .map_or(0.0, |x| x.signum())
}

/// The one-widening box support bounds the exact value of `aᵀx` at every
/// corner (`a_i` at an end, `x_i = m_i ± r_i`; exact by FMA products and
/// an expansion sum), over directions and boxes of mixed scales, signs
/// and zeros.
#[test]
fn box_support_bounds_every_corner() {
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let value = |rnd: &mut dyn FnMut() -> f64| -> f64 {
        let mag = 10f64.powf(rnd() * 24.0 - 16.0);
        match (rnd() * 6.0) as u32 {
            0 => 0.0,
            1 => -mag,
            _ => mag * (2.0 * rnd() - 1.0),
        }
    };
    let mut checked = 0;
    for _ in 0..20_000 {
        let a: IVec3 = IVec3::from_fn(|_, _| {
            let c = value(&mut rnd);
            Interval::hull_of(c, c + c.abs() * 1e-9 * rnd())
        });
        let m: [f64; 3] = std::array::from_fn(|_| value(&mut rnd));
        let r: [f64; 3] = std::array::from_fn(|_| value(&mut rnd).abs() * rnd());
        let (hi, lo) = SupportForm::new(&a).box_support(&m, &r);
        for corner in 0..64u32 {
            // hi − Σ a_i (m_i + s_i r_i) ≥ 0 and lo − Σ … ≤ 0, exactly
            let mut terms = Vec::with_capacity(13);
            for i in 0..3 {
                let ai = if corner >> i & 1 == 0 {
                    a[i].lo()
                } else {
                    a[i].hi()
                };
                let s = if corner >> (i + 3) & 1 == 0 {
                    -1.0
                } else {
                    1.0
                };
                for x in [m[i], s * r[i]] {
                    let p = ai * x;
                    terms.push(-p);
                    terms.push(-ai.mul_add(x, -p));
                }
            }
            terms.push(hi);
            assert!(
                exact_sign(&terms) >= 0.0,
                "a={a:?} m={m:?} r={r:?}: hi {hi:e}"
            );
            *terms.last_mut().unwrap() = lo;
            assert!(
                exact_sign(&terms) <= 0.0,
                "a={a:?} m={m:?} r={r:?}: lo {lo:e}"
            );
            checked += 1;
        }
        // and the bounds are tight: within 1e-12 relative of the interval sums
        let width = hi - lo;
        let spread: f64 = (0..3)
            .map(|i| a[i].rad() * m[i].abs() + a[i].mag() * r[i])
            .sum();
        let scale: f64 = (0..3).map(|i| a[i].mag() * (m[i].abs() + r[i])).sum();
        assert!(
            width <= 2.0 * spread + 1e-12 * scale + 1e-150,
            "{width:e} vs {spread:e}"
        );
    }
    assert_eq!(checked, 20_000 * 64);
}

/// The float sampled input supports contain the outward-rounded interval
/// evaluation of the same formula and are as tight to rounding: PD and
/// PID gains, fine and coarse clocks, every class, hold and direction,
/// one and two phases (the split before, inside and after the horizon).
#[test]
fn sampled_input_supports_agree_with_intervals() {
    let cases = [
        (&[5.0][..], &[60.0][..], &[0.0][..], 1e-3, 4e-3),
        (&[400.0], &[20.0], &[0.0], 4e-3, 4e-3),
        (&[100.0], &[20.0], &[50.0], 2e-3, 4e-3),
        (&[100.0], &[20.0], &[50.0], 8e-3, 4e-3),
    ];
    let mut checked = 0;
    for (kp, kv, ki, dt, ts) in cases {
        let reach = ErrorReach::new(kp, kv, ki, dt, 200, ts).unwrap();
        let jr = &reach.joints[0];
        let InputTable::Sampled { ends, .. } = &jr.input else {
            panic!("a sampled table for T_s = {ts}");
        };
        let holds = ends[0].len() + 3;
        for w in [
            InputPhases::constant(0.7),
            InputPhases::constant(0.0),
            InputPhases {
                before: 0.3,
                after: 2.5,
                split: 0.0,
            },
            InputPhases {
                before: 0.3,
                after: 2.5,
                split: 0.013,
            },
            InputPhases {
                before: 1.0,
                after: 40.0,
                split: 0.1,
            },
            InputPhases {
                before: 1.0,
                after: 40.0,
                split: 10.0,
            },
        ] {
            for p in 0..ends.len() - 1 {
                for h in 0..holds {
                    for d in 0..DIRECTIONS {
                        let f = jr.input.sampled_support(p, h, d, &w, ts);
                        let i = jr.input.sampled_support_intervals(p, h, d, &w, ts);
                        assert!(
                            i <= f && f <= i * (1.0 + 1e-13) + 1e-150,
                            "class {p} hold {h} dir {d} {w:?}: float {f} vs intervals {i}"
                        );
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked > 1000, "{checked}");
}

#[test]
fn pd_error_sets_contain_simulated_errors() {
    for (dt, ts) in CLOCKS {
        let steps = (0.4 / dt) as usize;
        let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], dt, steps, ts).unwrap();
        check(&reach, [0.0, 2e-3, -0.01], [0.0, 1e-4, 1e-3], 0.5);
        // stiffer gains, complex poles
        let reach = ErrorReach::new(&[400.0], &[20.0], &[0.0], dt, steps, ts).unwrap();
        check(&reach, [0.0, -1e-3, 0.05], [0.0, 1e-5, 1e-4], 2.0);
    }
}

#[test]
fn pid_error_sets_contain_simulated_errors() {
    for (dt, ts) in CLOCKS {
        let steps = (0.4 / dt) as usize;
        let reach = ErrorReach::new(&[100.0], &[20.0], &[50.0], dt, steps, ts).unwrap();
        check(&reach, [1e-3, 2e-3, -0.01], [0.0, 1e-4, 1e-3], 1.0);
    }
}

/// The sampled sets are not the continuous ones: holding the feedback
/// lets the error run further between samples.
#[test]
fn sampling_widens_the_sets_only_a_little_for_small_gains() {
    let cont = ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 100, 0.0).unwrap();
    let samp = ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 100, 4e-3).unwrap();
    let init = InitialError {
        center: [0.0, 1e-3, -0.02].map(Interval::point),
        radius: [0.0, 1e-5, 1e-4],
    };
    let bc = bounds(&cont.joints[0], &init, &InputPhases::constant(0.1), 100);
    let bs = bounds(&samp.joints[0], &init, &InputPhases::constant(0.1), 100);
    // ė decays a little later sampled; never more than twice as wide
    for k in [1, 5, 20, 99] {
        assert!(bs[k].ed.width() <= 2.0 * bc[k].ed.width() + 1e-6, "k={k}");
    }
}

#[test]
fn without_disturbance_and_uncertainty_the_sets_are_thin() {
    for (dt, ts) in CLOCKS {
        let steps = (0.2 / dt) as usize;
        let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], dt, steps, ts).unwrap();
        let init = InitialError {
            center: [0.0, 1e-3, 0.0].map(Interval::point),
            radius: [0.0; 3],
        };
        let b = bounds(&reach.joints[0], &init, &InputPhases::constant(0.0), steps)[steps / 5];
        // e moves by at most |ė|·δ over an interval, ė is O(e·Kp·δ)
        assert!(b.e.width() < 1e-5, "{:?}", b.e);
        assert!(b.e.contains(1e-3 * 0.99) || b.e.lo() < 1e-3);
    }
}

#[test]
fn bad_parameters_are_refused() {
    assert!(matches!(
        ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 10, -1.0),
        Err(ReachError::BadSampleTime { .. })
    ));
    assert!(matches!(
        ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 10, 3e-3),
        Err(ReachError::NotCommensurate { .. })
    ));
    assert!(matches!(
        ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 0, 0.0),
        Err(ReachError::NoSteps)
    ));
    assert!(matches!(
        ErrorReach::new(&[5.0], &[60.0, 1.0], &[0.0], 4e-3, 10, 0.0),
        Err(ReachError::Length { .. })
    ));
}

/// Two phases: the bound `W₁` before the split and `W₂ ≥ W₁` after
/// contain a disturbance that switches from one to the other there, and
/// are tighter than the larger bound throughout.
#[test]
fn phased_bounds_contain_a_switching_disturbance() {
    for (dt, ts) in CLOCKS {
        let steps = (0.6 / dt) as usize;
        let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], dt, steps, ts).unwrap();
        let j = &reach.joints[0];
        let init = InitialError {
            center: [0.0, 1e-3, -2e-3].map(Interval::point),
            radius: [0.0, 1e-5, 1e-4],
        };
        let split = 0.1606;
        let (w1, w2) = (0.2, 1.0);
        let phases = InputPhases {
            before: w1,
            after: w2,
            split,
        };
        let b = bounds(j, &init, &phases, steps);
        for sign in [-1.0, 1.0] {
            for flip in [false, true] {
                let u = move |t: f64| {
                    let s = if flip && (t / 0.011) as i64 % 2 == 1 {
                        -sign
                    } else {
                        sign
                    };
                    s * if t < split { w1 } else { w2 }
                };
                for corner in [[-1.0, -1.0], [1.0, 1.0], [1.0, -1.0]] {
                    let x0 = [0.0, 1e-3 + corner[0] * 1e-5, -2e-3 + corner[1] * 1e-4];
                    let samples = simulate(j, ts, x0, u, 0.6);
                    assert_inside(&b, dt, &samples, "phases");
                }
            }
        }
        let wide = bounds(j, &init, &InputPhases::constant(w2), steps);
        let k = (0.4 / dt) as usize;
        assert!(b[k].ed.width() < wide[k].ed.width(), "dt={dt} ts={ts}");
    }
}

/// The pulse bound holds the response to an input of size 1 on the
/// window from a join (anywhere, not on the grid) to the next sample —
/// or to the one after when a sample falls on the join and still sees
/// the old piece — at every later time, and decays.
#[test]
fn pulse_bound_holds_a_late_window() {
    for (dt, ts) in CLOCKS.into_iter().filter(|c| c.1 > 0.0) {
        let steps = (0.5 / dt) as usize;
        let reach = ErrorReach::new(&[5.0], &[60.0], &[0.0], dt, steps, ts).unwrap();
        let j = &reach.joints[0];
        for join in [0.0013, 0.0107, 0.05, 0.048] {
            // a join exactly on a sample (0.048) keeps the old piece for a whole hold
            let next = ((join / ts).floor() + 1.0) * ts;
            for sign in [-1.0f64, 1.0] {
                let u = move |t: f64| if t >= join && t < next { sign } else { 0.0 };
                for (t, e, ed, fb) in simulate(j, ts, [0.0; 3], u, 0.5) {
                    if t < join {
                        continue;
                    }
                    let bound = |d: usize| j.pulse(t, join, d) + 1e-12;
                    assert!(
                        e.abs() <= bound(0),
                        "dt={dt} ts={ts} join={join} t={t}: e={e} > {}",
                        bound(0)
                    );
                    assert!(
                        ed.abs() <= bound(1),
                        "dt={dt} ts={ts} join={join} t={t}: ė={ed}"
                    );
                    assert!(
                        fb.abs() <= bound(2),
                        "dt={dt} ts={ts} join={join} t={t}: fb={fb}"
                    );
                }
            }
        }
        // the fast mode has decayed after 0.2 s: ė's bound is far below its peak
        assert!(
            j.pulse(0.25, 0.0, 1) < 0.01 * j.pulse_peak(1),
            "dt={dt} ts={ts}"
        );
    }
    let none = ErrorReach::new(&[5.0], &[60.0], &[0.0], 4e-3, 10, 0.0).unwrap();
    assert_eq!(none.joints[0].pulse(0.0, 0.0, 2), 0.0);
}

/// The horizon-wide gains bound every interval's bound.
#[test]
fn gains_bound_every_interval() {
    for (dt, ts) in CLOCKS {
        let steps = (1.0 / dt) as usize;
        let reach = ErrorReach::new(&[100.0], &[20.0], &[50.0], dt, steps, ts).unwrap();
        let j = &reach.joints[0];
        let init = InitialError {
            center: [1e-3, -2e-3, 0.01].map(Interval::point),
            radius: [0.0, 1e-5, 1e-4],
        };
        let sb = j.state_bound(&init);
        let b = bounds(j, &init, &InputPhases::constant(0.7), steps);
        for iv in &b {
            for d in 0..3 {
                assert!(
                    iv.get(d).mag() <= sb[d] + 0.7 * j.input_gain[d] * (1.0 + 1e-12),
                    "dt={dt} ts={ts} d={d}"
                );
            }
        }
    }
}

/// A block's bounds hold the hull of its intervals' bounds (every clock,
/// PD and PID, boxes of every size and sign), and past the first
/// blocks they are not much wider than that hull.
#[test]
fn block_bounds_hold_their_intervals() {
    let boxes = [
        ([0.0, 2e-3, -0.01], [0.0, 1e-4, 1e-3]),
        ([1e-3, -5e-2, 0.3], [1e-6, 1e-3, 0.02]),
        ([0.0, 0.0, 0.0], [0.0, 1e-6, 1e-5]),
    ];
    for (dt, ts) in CLOCKS {
        let steps = (1.0 / dt) as usize + 3; // a short last block
        for (kp, kv, ki) in [(5.0, 60.0, 0.0), (400.0, 20.0, 0.0), (100.0, 20.0, 50.0)] {
            let reach = ErrorReach::new(&[kp], &[kv], &[ki], dt, steps, ts).unwrap();
            let j = &reach.joints[0];
            assert_eq!(j.blocks(), steps.div_ceil(HOM_BLOCK));
            for (c, r) in boxes {
                let init = InitialError {
                    center: c.map(Interval::point),
                    radius: r,
                };
                let mut hom = vec![ErrorInterval::ZERO; steps];
                j.homogeneous(&init, 0, &mut hom);
                for b in 0..j.blocks() {
                    let ks = b * HOM_BLOCK..((b + 1) * HOM_BLOCK).min(steps);
                    let exact = hom[ks.clone()]
                        .iter()
                        .skip(1)
                        .fold(hom[ks.start], |h, e| h.hull(e));
                    let blk = j.homogeneous_block(&init, b);
                    for d in 0..DIRECTIONS {
                        let (x, y) = (exact.get(d), blk.get(d));
                        let what =
                            format!("dt={dt} ts={ts} k=({kp},{kv},{ki}) box={c:?} block {b} d={d}");
                        assert!(
                            y.lo() <= x.lo() && x.hi() <= y.hi(),
                            "{what}: {y:?} does not hold {x:?}"
                        );
                        // with the paper's gains (poles −0.08 and −60 /s) a
                        // block from 0.1 s on is at most 20 % (and 1e-12)
                        // wider than its intervals' hull; oscillating
                        // gains change more within a block
                        if kp == 5.0 && b as f64 * HOM_BLOCK as f64 * dt >= 0.1 {
                            assert!(
                                y.width() <= 1.2 * x.width() + 1e-12,
                                "{what}: {y:?} against {x:?}"
                            );
                        }
                    }
                }
            }
        }
    }
}
