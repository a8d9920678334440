// The benchmark requests (included with `include!`): the PUMA 560 swinging
// towards a light curtain, 2 candidates (follow, stop) or 4 (follow, reduce to
// 75 %, reduce to 50 %, stop), the curtain far (3 m) or near (1.25 m).

use reachguard::trajectory::{PathState, Trajectory, reduce_speed, rest_to_rest};
use reachguard::verify::{Candidate, Human, LightCurtain, Options, MeasuredState, VerifyRequest};

pub fn request(m: &Trajectory, t0: f64, cycle: f64, offset: f64, four: bool) -> VerifyRequest {
    let s = m.state_at(t0).unwrap();
    let mut candidates = vec![Candidate::follow(
        "follow",
        m.slice(t0 + cycle, t0 + 2.0 * cycle).unwrap(),
    )];
    if four {
        for (name, speed) in [("reduce75", 0.75), ("reduce50", 0.5)] {
            let r = reduce_speed(m, PathState::nominal(t0 + cycle), speed, cycle).unwrap();
            candidates.push(Candidate::follow(name, r.trajectory));
        }
    }
    candidates.push(Candidate::stop("stop"));
    VerifyRequest {
        state: MeasuredState::new(s.q.clone(), s.qd.clone()),
        state_uncertainty: None,
        committed: m.slice(t0, t0 + cycle).unwrap(),
        candidates,
        human: Human {
            light_curtains: vec![LightCurtain {
                normal: [1.0, 0.0, 0.0],
                offset,
                since_interrupted: None,
            }],
            v_max: Some(2.0),
            response_time: Some(0.05),
        },
        options: Options::default(),
    }
}

pub fn cases() -> Vec<(&'static str, VerifyRequest)> {
    let a = [-1.4, 0.0, -1.4, 0.0, 0.0, 0.0];
    let b = [-0.2, 0.0, -1.4, 0.0, 0.0, 0.0];
    let m = rest_to_rest(&a, &b, 2.4).unwrap();
    vec![
        ("verify_2_candidates_far", request(&m, 1.1, 0.1, 3.0, false)),
        (
            "verify_2_candidates_near",
            request(&m, 1.1, 0.1, 1.25, false),
        ),
        ("verify_4_candidates_far", request(&m, 1.1, 0.1, 3.0, true)),
        (
            "verify_4_candidates_near",
            request(&m, 1.1, 0.1, 1.25, true),
        ),
    ]
}

