//! Building the tables of every joint once per gains, step and sample time:
//! the continuous law from Taylor enclosures of `e^{Aδ}` (`docs/maths.md` §2,
//! "Taylor enclosure", "Time-interval correction", "Input set"), the sampled
//! law from the exact hold transition `M(τ)` and its powers `Ψ^h` (§3.2), the
//! pulse table of a join inside a hold (§3.5, "Pulses"), and the horizon-wide
//! gains every law derives from its segments (§2, "Blocks"; §3.3).

use nalgebra::SMatrix;

use super::forms::{Forms, block_forms};
use super::hold::{Clock, HoldGrid, hold_at, hold_chord_error, hold_polynomials, input_box};
use super::input::InputTable;
use super::{
    DIRECTIONS, ERR_DIM, ErrorReach, IMat3, IVec3, InputPhases, JointErrorReach, ReachError, Vec3,
};
use crate::interval::Interval;
use crate::reach::expm::{ExpmError, Taylor};

fn l1(v: &IVec3) -> Interval {
    v.iter().map(|x| Interval::point(x.mag())).sum()
}

fn directions(kp: f64, kv: f64, ki: f64) -> [IVec3; DIRECTIONS] {
    [
        Vec3::new(0.0, 1.0, 0.0).map(Interval::point),
        Vec3::new(0.0, 0.0, 1.0).map(Interval::point),
        Vec3::new(ki, kp, kv).map(Interval::point),
    ]
}

/// `Σ_i |v_i| c_i`: the support of `box(c)` along `v`.
fn weighted(v: &IVec3, c: &[f64; ERR_DIM]) -> Interval {
    (0..ERR_DIM)
        .map(|i| Interval::point(v[i].mag()) * Interval::point(c[i]))
        .sum()
}

/// What a law's construction hands to [`JointErrorReach::finish`]: the
/// gains, the grid and the tables it computed.
struct JointTables {
    /// Position gain, 1/s².
    kp: f64,
    /// Velocity gain, 1/s.
    kv: f64,
    /// Integral gain, 1/s³.
    ki: f64,
    /// Support forms per segment, in time order.
    segments: Vec<[Forms; DIRECTIONS]>,
    /// Segments per grid interval.
    segments_per_interval: usize,
    /// The input part for `W = 1`.
    input: InputTable,
    /// The input part's bound over the whole horizon per unit `W`.
    input_gain: [f64; DIRECTIONS],
    /// The pulse table (`[0.0]` per direction for the continuous law).
    pulse: [Vec<f64>; DIRECTIONS],
    /// How the grid sits against the samples.
    clock: Clock,
    /// Time step `δ`, s.
    dt: f64,
    /// The drive's sample time `T_s`, s (0: continuous law).
    sample_time: f64,
    /// Number of time intervals.
    steps: usize,
}

/// The hold transitions of one joint's sampled law: per position class `M`
/// at its two ends and its chord error, the class ends `M(τ_p)`,
/// `p = 0 ..= classes` (shared by neighbours), `Ψ = M(T_s)`, the directions
/// and the one-hold input box `c(T_s)`.
struct SampledHold {
    class_mats: Vec<(IMat3, IMat3, IMat3)>,
    boundaries: Vec<IMat3>,
    psi: IMat3,
    dirs: [IVec3; DIRECTIONS],
    cs: [f64; ERR_DIM],
}

/// What [`SampledHold::tabulate`] computes over the holds: the lag sums at
/// the class ends and through the chord errors, the segments' support forms
/// and the pulse table.
struct SampledTables {
    ends: Vec<Vec<[Interval; DIRECTIONS]>>,
    chord: Vec<Vec<[Interval; DIRECTIONS]>>,
    segments: Vec<[Forms; DIRECTIONS]>,
    pulse: [Vec<f64>; DIRECTIONS],
}

impl SampledHold {
    /// The transitions for gains `kp, kv, ki`, the position classes
    /// `classes` (`[τa, τb]` within a hold, s) and the sample time `ts` (s).
    fn new(kp: f64, kv: f64, ki: f64, classes: &[(f64, f64)], ts: f64) -> Self {
        let poly = hold_polynomials(kp, kv, ki);
        let class_mats: Vec<(IMat3, IMat3, IMat3)> = classes
            .iter()
            .map(|&(ta, tb)| {
                (
                    hold_at(&poly, ta),
                    hold_at(&poly, tb),
                    hold_chord_error(&poly, ta, tb),
                )
            })
            .collect();
        // the class ends: M(τ_p), p = 0 ..= classes (shared by neighbours)
        let mut boundaries: Vec<IMat3> = class_mats.iter().map(|c| c.0).collect();
        boundaries.push(class_mats.last().expect("a class").1);
        let psi = hold_at(&poly, ts);
        let dirs = directions(kp, kv, ki);
        let cs = input_box(ts);
        SampledHold {
            class_mats,
            boundaries,
            psi,
            dirs,
            cs,
        }
    }

    /// Appends to the lag sums `acc` the one-hold input set's support along
    /// `mᵀ d` for every direction `d` (`m = M Ψ^lag`).
    fn push_lag(&self, acc: &mut Vec<[Interval; DIRECTIONS]>, m: &IMat3) {
        let last = *acc.last().expect("starts with zero");
        let next: [Interval; DIRECTIONS] =
            std::array::from_fn(|k| last[k] + weighted(&(m.transpose() * self.dirs[k]), &self.cs));
        acc.push(next);
    }

    /// The tables over `holds` holds, keeping the first `max_segments`
    /// segments' forms.
    fn tabulate(&self, holds: usize, max_segments: usize) -> SampledTables {
        let (boundaries, class_mats, dirs, cs) =
            (&self.boundaries, &self.class_mats, &self.dirs, &self.cs);
        let zero = vec![[Interval::ZERO; DIRECTIONS]];
        let mut ends: Vec<Vec<[Interval; DIRECTIONS]>> = vec![zero.clone(); boundaries.len()];
        let mut chord: Vec<Vec<[Interval; DIRECTIONS]>> = vec![zero; class_mats.len()];
        let mut power = IMat3::identity(); // Ψ^h
        let mut segments = Vec::with_capacity(max_segments);
        let mut pulse: [Vec<f64>; DIRECTIONS] = Default::default();
        // lag sums of the one-hold input set's support along (M Ψ^lag)ᵀ d
        for _ in 0..holds {
            for (b, acc) in boundaries.iter().zip(ends.iter_mut()) {
                self.push_lag(acc, &(b * power));
            }
            let mut hold_peak = [0.0f64; DIRECTIONS];
            for (p, (ma, mb, dev)) in class_mats.iter().enumerate() {
                let (a_m, b_m, d_m) = (ma * power, mb * power, dev * power);
                self.push_lag(&mut chord[p], &d_m);
                let forms: [Forms; DIRECTIONS] = std::array::from_fn(|k| {
                    let d = &dirs[k];
                    Forms::new(
                        &(a_m.transpose() * d),
                        &(b_m.transpose() * d),
                        &(d_m.transpose() * d),
                    )
                });
                for (k, f) in forms.iter().enumerate() {
                    let peak = f.peak();
                    let v = (0..ERR_DIM)
                        .map(|i| Interval::point(peak[i]) * Interval::point(cs[i]))
                        .sum::<Interval>()
                        .hi();
                    hold_peak[k] = hold_peak[k].max(v);
                }
                if segments.len() < max_segments {
                    segments.push(forms);
                }
            }
            for k in 0..DIRECTIONS {
                pulse[k].push(hold_peak[k]);
            }
            power *= self.psi;
        }
        for p in pulse.iter_mut() {
            for h in (0..p.len().saturating_sub(1)).rev() {
                p[h] = p[h].max(p[h + 1]);
            }
        }
        SampledTables {
            ends,
            chord,
            segments,
            pulse,
        }
    }

    /// The current hold's part per class: the support of `box(c(τb))` along
    /// every direction, rounded up.
    fn tails(&self, classes: &[(f64, f64)]) -> Vec<[f64; DIRECTIONS]> {
        classes
            .iter()
            .map(|&(_, tb)| {
                let c = input_box(tb);
                std::array::from_fn(|k| weighted(&self.dirs[k], &c).hi())
            })
            .collect()
    }
}

impl JointErrorReach {
    fn new(
        kp: f64,
        kv: f64,
        ki: f64,
        dt: f64,
        steps: usize,
        sample_time: f64,
    ) -> Result<Self, ReachError> {
        if sample_time == 0.0 {
            Self::continuous(kp, kv, ki, dt, steps)
        } else {
            Self::sampled(kp, kv, ki, dt, steps, sample_time)
        }
    }

    /// The continuous law: Taylor enclosures of `e^{Aδ}` (CORA 'standard').
    fn continuous(kp: f64, kv: f64, ki: f64, dt: f64, steps: usize) -> Result<Self, ReachError> {
        let a = SMatrix::<f64, ERR_DIM, ERR_DIM>::new(0.0, 1.0, 0.0, 0.0, 0.0, 1.0, -ki, -kp, -kv);
        let b = Vec3::new(0.0, 0.0, 1.0);
        let taylor = Taylor::new(&a, &b, dt)?;
        let dirs = directions(kp, kv, ki);
        // one-step input set P(δ) = ⊕ᵢ gᵢ·[−1, 1] ⊕ box(ρ_u): its support along v
        let input_support = |v: &IVec3| -> Interval {
            let mut h = Interval::ZERO;
            for g in &taylor.input_terms {
                h += Interval::point(v.dot(g).mag());
            }
            h + l1(v) * Interval::point(taylor.input_remainder)
        };
        let mut phi = IMat3::identity();
        let mut input_acc = [Interval::ZERO; DIRECTIONS];
        let mut acc = Vec::with_capacity(steps);
        let mut segments = Vec::with_capacity(steps);
        for _ in 0..steps {
            let next = phi * taylor.phi;
            let fphi = taylor.correction * phi;
            let forms: [Forms; DIRECTIONS] = std::array::from_fn(|k| {
                let d = &dirs[k];
                let a0 = phi.transpose() * d;
                input_acc[k] += input_support(&a0); // lag = current step: Φ_kᵀ d
                Forms::new(&a0, &(next.transpose() * d), &(fphi.transpose() * d))
            });
            acc.push(input_acc);
            segments.push(forms);
            phi = next;
        }
        let input_gain = std::array::from_fn(|d| input_acc[d].hi());
        Ok(Self::finish(JointTables {
            kp,
            kv,
            ki,
            segments,
            segments_per_interval: 1,
            input: InputTable::Continuous { acc },
            input_gain,
            pulse: std::array::from_fn(|_| vec![0.0]),
            clock: Clock::Continuous,
            dt,
            sample_time: 0.0,
            steps,
        }))
    }

    /// The sampled law: the exact hold transition `M(τ)`.
    fn sampled(
        kp: f64,
        kv: f64,
        ki: f64,
        dt: f64,
        steps: usize,
        ts: f64,
    ) -> Result<Self, ReachError> {
        let clock = Clock::sampled(dt, ts)?;
        let HoldGrid {
            classes,
            segments_per_interval: spi,
            holds,
        } = clock.hold_grid(dt, ts, steps);
        let hold = SampledHold::new(kp, kv, ki, &classes, ts);
        let SampledTables {
            ends,
            chord,
            segments,
            pulse,
        } = hold.tabulate(holds, steps * spi);
        let tail = hold.tails(&classes);
        let table = InputTable::Sampled { ends, chord, tail };
        let input_gain = std::array::from_fn(|k| {
            (0..classes.len())
                .map(|p| table.sampled_support(p, holds, k, &InputPhases::constant(1.0), ts))
                .fold(0.0, f64::max)
        });
        Ok(Self::finish(JointTables {
            kp,
            kv,
            ki,
            segments,
            segments_per_interval: spi,
            input: table,
            input_gain,
            pulse,
            clock,
            dt,
            sample_time: ts,
            steps,
        }))
    }

    /// Derives the gains from the segments and assembles the tables.
    fn finish(tables: JointTables) -> Self {
        let JointTables {
            kp,
            kv,
            ki,
            segments,
            segments_per_interval,
            input,
            input_gain,
            pulse,
            clock,
            dt,
            sample_time,
            steps,
        } = tables;
        // a jump of the error state inside a hold moves open-loop until the
        // next sample: |e^{A₀σ}Δ|∞ ≤ (1 + σ + σ²/2)|Δ|∞, σ ≤ T_s
        let ts = Interval::point(sample_time);
        let open_loop = (Interval::ONE + ts + ts * ts * Interval::point(0.5)).hi();
        let mut state_gain = [[0.0f64; ERR_DIM]; DIRECTIONS];
        let mut jump_gain = [0.0f64; DIRECTIONS];
        for seg in &segments {
            for (k, f) in seg.iter().enumerate() {
                let peak = f.peak();
                let mut sum = Interval::ZERO;
                for i in 0..ERR_DIM {
                    state_gain[k][i] = state_gain[k][i].max(peak[i]);
                    sum += Interval::point(peak[i]);
                }
                jump_gain[k] = jump_gain[k].max((sum * Interval::point(open_loop)).hi());
            }
        }
        let blocks = block_forms(&segments, segments_per_interval, steps);
        JointErrorReach {
            kp,
            kv,
            ki,
            jump_gain,
            state_gain,
            input_gain,
            segments,
            blocks,
            segments_per_interval,
            input,
            pulse,
            clock,
            dt,
            sample_time,
            steps,
        }
    }
}

impl ErrorReach {
    /// Precomputes the tables for gains `kp, kv, ki` (per joint; `ki = 0` for
    /// PD), step `dt` (s), `steps` intervals and the drive's sample time
    /// `sample_time` (s; 0 for a continuous law, otherwise a whole multiple
    /// or divisor of `dt`).
    pub fn new(
        kp: &[f64],
        kv: &[f64],
        ki: &[f64],
        dt: f64,
        steps: usize,
        sample_time: f64,
    ) -> Result<Self, ReachError> {
        let n = kp.len();
        for (what, v) in [("kv", kv), ("ki", ki)] {
            if v.len() != n {
                return Err(ReachError::Length {
                    what,
                    expected: n,
                    got: v.len(),
                });
            }
        }
        if steps == 0 {
            return Err(ReachError::NoSteps);
        }
        if !(sample_time.is_finite() && sample_time >= 0.0) {
            return Err(ReachError::BadSampleTime { value: sample_time });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ReachError::Expm(ExpmError::BadStep { dt }));
        }
        let joints = (0..n)
            .map(|j| JointErrorReach::new(kp[j], kv[j], ki[j], dt, steps, sample_time))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ErrorReach {
            dt,
            sample_time,
            steps,
            joints,
        })
    }
}
