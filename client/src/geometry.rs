//! Distances between capsules (a segment swept by a ball): the true robot's
//! links against the true person's body parts, all in the base frame.

use reachguard::robot::Capsule;

/// A point or vector in the base frame, m.
pub type P3 = [f64; 3];

fn sub(a: P3, b: P3) -> P3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: P3, b: P3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn at(a: P3, d: P3, s: f64) -> P3 {
    [a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]]
}

/// The least distance between the segments `p1`–`q1` and `p2`–`q2` (m), by
/// the clamped closest-point parameters (Ericson, *Real-Time Collision
/// Detection*, §5.1.9), degenerate segments included.
pub fn segment_distance(p1: P3, q1: P3, p2: P3, q2: P3) -> f64 {
    let d1 = sub(q1, p1);
    let d2 = sub(q2, p2);
    let r = sub(p1, p2);
    let a = dot(d1, d1);
    let e = dot(d2, d2);
    let f = dot(d2, r);
    let eps = 1e-18;
    let (s, t);
    if a <= eps && e <= eps {
        s = 0.0;
        t = 0.0;
    } else if a <= eps {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = dot(d1, r);
        if e <= eps {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > eps * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    let c1 = at(p1, d1, s);
    let c2 = at(p2, d2, t);
    let d = sub(c1, c2);
    dot(d, d).sqrt()
}

/// The signed distance between the surfaces of two capsules (m): negative
/// when they overlap.
pub fn capsule_distance(a: &Capsule, b: &Capsule) -> f64 {
    segment_distance(a.a, a.b, b.a, b.b) - a.radius - b.radius
}

/// The least value of `nᵀx` over the capsule `c` (`n` a unit vector), m.
pub fn min_along(c: &Capsule, n: P3) -> f64 {
    dot(n, c.a).min(dot(n, c.b)) - c.radius
}

/// The greatest value of `nᵀx` over the capsule `c` (`n` a unit vector), m.
pub fn max_along(c: &Capsule, n: P3) -> f64 {
    dot(n, c.a).max(dot(n, c.b)) + c.radius
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against a dense sampling of both segments.
    #[test]
    fn segment_distance_matches_brute_force() {
        let mut seed = 1u64;
        let mut r = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for case in 0..300 {
            let mut p = [[0.0; 3]; 4];
            for v in p.iter_mut() {
                *v = [r(), r(), r()];
            }
            if case % 5 == 0 {
                p[1] = p[0]; // a point
            }
            if case % 7 == 0 {
                // parallel
                let d = sub(p[1], p[0]);
                p[3] = at(p[2], d, 0.7);
            }
            let fast = segment_distance(p[0], p[1], p[2], p[3]);
            let mut slow = f64::INFINITY;
            let n = 200;
            for i in 0..=n {
                let x = at(p[0], sub(p[1], p[0]), i as f64 / n as f64);
                for j in 0..=n {
                    let y = at(p[2], sub(p[3], p[2]), j as f64 / n as f64);
                    let d = sub(x, y);
                    slow = slow.min(dot(d, d).sqrt());
                }
            }
            assert!(fast <= slow + 1e-12, "case {case}: {fast} > {slow}");
            assert!(slow - fast < 2e-2, "case {case}: {fast} ≪ {slow}");
        }
    }

    #[test]
    fn capsule_distance_and_extent() {
        let a = Capsule {
            a: [0.0, 0.0, 0.0],
            b: [0.0, 0.0, 1.0],
            radius: 0.1,
        };
        let b = Capsule {
            a: [0.5, 0.0, 0.5],
            b: [0.5, 1.0, 0.5],
            radius: 0.2,
        };
        assert!((capsule_distance(&a, &b) - 0.2).abs() < 1e-12);
        assert!((min_along(&b, [1.0, 0.0, 0.0]) - 0.3).abs() < 1e-12);
        assert!((max_along(&a, [0.0, 0.0, 1.0]) - 1.1).abs() < 1e-12);
    }
}
