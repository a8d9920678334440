//! Quintic polynomials: the master trajectory and the Hermite joins.
//!
//! Paper Sec. V-A: the master trajectory from the current state to the goal
//! has six constraints per joint — position, velocity and acceleration at both
//! ends — and is a polynomial in time of degree 5; the paper's simulation
//! (Sec. VII) uses the quintic between rest states. The general quintic from
//! `(q0, qd0, qdd0)` to `(q1, qd1, qdd1)` over `T` (the Hermite quintic) is what
//! reduce / restore speed use to join the current state to the master path.
//!
//! The coefficients are computed in the normalised time `u = t/T`, where the
//! formulas are well conditioned, then scaled by `T^-k`:
//!
//! ```text
//! p0 = q0            p1 = qd0 T           p2 = qdd0 T²/2
//! p3 =  10 Δ −  6 qd0 T − 4 qd1 T − 1.5 qdd0 T² + 0.5 qdd1 T²
//! p4 = −15 Δ +  8 qd0 T + 7 qd1 T + 1.5 qdd0 T² −     qdd1 T²
//! p5 =   6 Δ −  3 qd0 T − 3 qd1 T − 0.5 qdd0 T² + 0.5 qdd1 T²      (Δ = q1 − q0)
//! ```
//!
//! Between rest states this is `q0 + Δ (10u³ − 15u⁴ + 6u⁵)`, with peak velocity
//! `1.875 Δ/T` at `u = ½` and peak acceleration `(10/√3) Δ/T²`.

use super::error::{TrajectoryError, all_finite, finite, length, positive_duration};
use super::piece::Piece;
use super::piecewise::Trajectory;
use super::polynomial::{MAX_COEFFS, Polynomial};
use super::state::JointState;

/// The Hermite quintic over `duration` (s) from `start = [q0 (rad), qd0 (rad/s),
/// qdd0 (rad/s²)]` at `τ = 0` to `end = [q1, qd1, qdd1]` at `τ = duration`.
/// Errors name `start[i]`, `end[i]` (non-finite) or `duration` (not finite and
/// positive, or so short that a coefficient overflows).
pub fn hermite_quintic(
    start: [f64; 3],
    end: [f64; 3],
    duration: f64,
) -> Result<Polynomial, TrajectoryError> {
    all_finite(&start, "start")?;
    all_finite(&end, "end")?;
    let t = positive_duration(duration, "duration")?;
    let [q0, v0, a0] = start;
    let [q1, v1, a1] = end;
    let dq = q1 - q0;
    let (v0t, v1t) = (v0 * t, v1 * t);
    let (a0t, a1t) = (a0 * t * t, a1 * t * t);
    let p = [
        q0,
        v0t,
        0.5 * a0t,
        10.0 * dq - 6.0 * v0t - 4.0 * v1t - 1.5 * a0t + 0.5 * a1t,
        -15.0 * dq + 8.0 * v0t + 7.0 * v1t + 1.5 * a0t - a1t,
        6.0 * dq - 3.0 * v0t - 3.0 * v1t - 0.5 * a0t + 0.5 * a1t,
    ];
    from_normalised(&p, t)
}

/// The quintic between rest states: from `q0` to `q1` (rad) over `duration`
/// (s) with zero velocity and acceleration at both ends.
pub fn rest_to_rest_quintic(
    q0: f64,
    q1: f64,
    duration: f64,
) -> Result<Polynomial, TrajectoryError> {
    finite(q0, || "q0".into())?;
    finite(q1, || "q1".into())?;
    let t = positive_duration(duration, "duration")?;
    let dq = q1 - q0;
    from_normalised(&[q0, 0.0, 0.0, 10.0 * dq, -15.0 * dq, 6.0 * dq], t)
}

/// Coefficients `p_k / T^k` of the polynomial whose normalised coefficients are
/// `p`. Overflow is blamed on the states (`start`: their combination `p`
/// overflowed) or on `duration` (too short: `T^-k` overflowed).
fn from_normalised(p: &[f64], t: f64) -> Result<Polynomial, TrajectoryError> {
    if p.iter().any(|v| !v.is_finite()) {
        return Err(TrajectoryError::Overflow {
            field: "start".into(),
        });
    }
    let mut c = [0.0; MAX_COEFFS];
    let mut tk = 1.0;
    for (k, &pk) in p.iter().enumerate() {
        c[k] = pk / tk;
        tk *= t;
    }
    Polynomial::new(&c[..p.len()]).map_err(|_| TrajectoryError::Overflow {
        field: "duration".into(),
    })
}

/// One piece of `duration` (s) joining `start` to `end` with a Hermite quintic
/// per joint (C² at both ends). Errors name `start.q[i]`, `end.qdd`, … or `duration`.
pub fn quintic_piece(
    start: &JointState,
    end: &JointState,
    duration: f64,
) -> Result<Piece, TrajectoryError> {
    let n = start.joints();
    start.validate(n, "start")?;
    end.validate(n, "end")?;
    positive_duration(duration, "duration")?;
    let mut polys = Vec::with_capacity(n);
    for j in 0..n {
        let p = hermite_quintic(
            [start.q[j], start.qd[j], start.qdd[j]],
            [end.q[j], end.qd[j], end.qdd[j]],
            duration,
        )?;
        polys.push(p);
    }
    Piece::from_polynomials(duration, &polys)
}

/// The master trajectory (paper Sec. V-A, VII): one piece of `duration` (s),
/// per joint the quintic from rest at `q0` to rest at `q1` (rad).
pub fn rest_to_rest(q0: &[f64], q1: &[f64], duration: f64) -> Result<Trajectory, TrajectoryError> {
    all_finite(q0, "q0")?;
    length(q1, q0.len(), "q1")?;
    all_finite(q1, "q1")?;
    positive_duration(duration, "duration")?;
    let polys = q0
        .iter()
        .zip(q1)
        .map(|(&a, &b)| rest_to_rest_quintic(a, b, duration))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Trajectory::single(Piece::from_polynomials(
        duration, &polys,
    )?))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn hermite_meets_all_six_conditions() {
        let cases = [
            ([0.3, -1.2, 4.0], [1.1, 0.7, -2.5], 0.1),
            ([-2.0, 0.0, 0.0], [2.5, 0.0, 0.0], 3.0),
            ([0.0, 1.5, 0.0], [0.0, -1.5, 9.0], 0.004),
            ([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0),
        ];
        for (s, e, t) in cases {
            let p = hermite_quintic(s, e, t).unwrap();
            assert!(p.degree() <= 5);
            assert!(close(p.eval(0.0), s[0], 1e-12));
            assert!(close(p.velocity(0.0), s[1], 1e-12));
            assert!(close(p.acceleration(0.0), s[2], 1e-12));
            assert!(close(p.eval(t), e[0], 1e-12), "{} {}", p.eval(t), e[0]);
            assert!(
                close(p.velocity(t), e[1], 1e-12),
                "{} {}",
                p.velocity(t),
                e[1]
            );
            assert!(
                close(p.acceleration(t), e[2], 1e-12),
                "{} {}",
                p.acceleration(t),
                e[2]
            );
        }
    }

    #[test]
    fn rest_to_rest_profile() {
        let p = rest_to_rest_quintic(0.5, 2.5, 2.0).unwrap();
        assert!(close(p.eval(1.0), 1.5, 1e-15));
        assert!(close(p.velocity(1.0), 1.875 * 2.0 / 2.0, 1e-14));
        for t in [0.0, 2.0] {
            assert!(p.velocity(t).abs() < 1e-14 && p.acceleration(t).abs() < 1e-13);
        }
        // Agrees with the general Hermite form.
        let h = hermite_quintic([0.5, 0.0, 0.0], [2.5, 0.0, 0.0], 2.0).unwrap();
        for k in 0..6 {
            assert!(close(p.coeffs()[k], h.coeffs()[k], 1e-15));
        }
        let traj = rest_to_rest(&[0.0, 1.0], &[1.0, -1.0], 2.0).unwrap();
        assert!(traj.validate(2).is_ok());
        let e = traj.end_state().unwrap();
        assert!(close(e.q[1], -1.0, 1e-14) && e.qd[1].abs() < 1e-14);
    }

    #[test]
    fn bad_arguments_are_named() {
        assert_eq!(
            hermite_quintic([0.0, f64::NAN, 0.0], [0.0; 3], 1.0)
                .unwrap_err()
                .field(),
            "start[1]"
        );
        assert_eq!(
            hermite_quintic([0.0; 3], [0.0; 3], 0.0)
                .unwrap_err()
                .field(),
            "duration"
        );
        assert_eq!(
            hermite_quintic([0.0; 3], [1.0, 0.0, 0.0], 1e-70)
                .unwrap_err()
                .field(),
            "duration"
        );
        assert_eq!(
            rest_to_rest(&[0.0], &[0.0, 1.0], 1.0).unwrap_err().field(),
            "q1"
        );
        assert_eq!(
            rest_to_rest(&[0.0], &[f64::INFINITY], 1.0)
                .unwrap_err()
                .field(),
            "q1[0]"
        );
        let s = JointState::at_rest(&[0.0, 0.0]);
        let mut e = JointState::at_rest(&[1.0, 1.0]);
        e.qdd.pop();
        assert_eq!(quintic_piece(&s, &e, 0.1).unwrap_err().field(), "end.qdd");
    }
}
