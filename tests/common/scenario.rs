//! Building verify requests for the PUMA 560: quintic master trajectories,
//! committed and candidate slices, light curtains.
#![allow(dead_code)]

use reachguard::trajectory::{Trajectory, rest_to_rest};
use reachguard::verify::{Candidate, Human, LightCurtain, MeasuredState, Options, VerifyRequest};

/// A rest-to-rest quintic master from `a` to `b` over `t` seconds.
pub fn master(a: &[f64], b: &[f64], t: f64) -> Trajectory {
    rest_to_rest(a, b, t).expect("valid master")
}

/// A request at time `t0` along `m` with a major cycle `cycle`: the state is
/// the desired state at `t0` (plus `offset` on q), committed = `[t0, t0+cycle]`,
/// a "follow" candidate `[t0+cycle, t0+2 cycle]` and a "stop" candidate.
pub fn request_along(
    m: &Trajectory,
    t0: f64,
    cycle: f64,
    curtains: Vec<LightCurtain>,
    include_sets: bool,
) -> VerifyRequest {
    let s = m.state_at(t0).unwrap();
    let committed = m.slice(t0, t0 + cycle).unwrap();
    let follow = m.slice(t0 + cycle, t0 + 2.0 * cycle).unwrap();
    VerifyRequest {
        state: MeasuredState::new(s.q.clone(), s.qd.clone()),
        state_uncertainty: None,
        committed,
        candidates: vec![Candidate::follow("follow", follow), Candidate::stop("stop")],
        human: Human {
            light_curtains: curtains,
            v_max: Some(2.0),
            response_time: Some(0.05),
        },
        options: Options { include_sets },
    }
}

/// The paper's light curtain: normal x, offset `d`.
pub fn curtain_x(d: f64) -> LightCurtain {
    LightCurtain {
        normal: [1.0, 0.0, 0.0],
        offset: d,
        since_interrupted: None,
    }
}
