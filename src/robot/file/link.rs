//! One `[[link]]` of the robot file checked and turned into a [`Link`]: the
//! DH parameters (angles in degrees to exact or outward-rounded sines and
//! cosines, the constant offset `p*`), the inertia (a positive semi-definite
//! tensor), the motor, the joint limits (converted inwards, so limit checks
//! stay conservative) and the collision capsules. Each check names its field
//! (`link[2].tau_limit`); the order of the checks is the order of the
//! messages a file with several errors gets, first one first.

use super::check::Check;
use super::schema::{FileCapsule, FileLink};
use crate::interval::Interval;
use crate::robot::{Capsule, Dh, JointLimits, Link, Motor, RobotFileError, Twist};

/// The most capsules one link may have.
pub const MAX_CAPSULES: usize = 16;

/// `[π]`: an enclosure of π (f64's PI is just below it).
fn pi_enclosure() -> Interval {
    Interval::raw(std::f64::consts::PI, std::f64::consts::PI.next_up())
}

/// An enclosure of `deg · π/180` rad.
fn deg_to_rad(deg: f64) -> Interval {
    Interval::point(deg) * pi_enclosure() / Interval::point(180.0)
}

/// Enclosures of `sin` and `cos` of an angle given in degrees: exact for
/// multiples of 90°, outward-rounded otherwise.
fn sin_cos_deg(deg: f64) -> (Interval, Interval) {
    let quarter = deg / 90.0;
    if quarter == quarter.round() && quarter.abs() < 1e15 {
        let k = (quarter.round() as i64).rem_euclid(4);
        let (s, c) = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][k as usize];
        (Interval::point(s), Interval::point(c))
    } else {
        deg_to_rad(deg).sin_cos()
    }
}

/// The inner value of a limit given in degrees: the converted bound rounded
/// towards the inside of the allowed range, so limit checks stay conservative.
fn limit_rad(deg: f64, lower: bool) -> f64 {
    let r = deg_to_rad(deg);
    if lower { r.hi() } else { r.lo() }
}

/// The checks of one link: the file's [`Check`] and the link's index, whose
/// fields are named `link[i].…`.
pub(super) struct LinkCheck<'a> {
    pub(super) ck: &'a Check<'a>,
    pub(super) index: usize,
}

impl LinkCheck<'_> {
    /// The path of the link's field `key`, e.g. `link[2].mass`.
    fn field(&self, key: &str) -> String {
        format!("link[{}].{key}", self.index)
    }

    /// The link of `l`, every value checked (DH parameters, inertia, motor,
    /// limits, capsules, in that order).
    pub(super) fn link(&self, l: &FileLink) -> Result<Link, RobotFileError> {
        let (ck, p) = (self.ck, |k: &str| self.field(k));
        let d = ck.finite(&p("d"), l.d)?;
        let a = ck.finite(&p("a"), l.a)?;
        let alpha_deg = ck.finite(&p("alpha_deg"), l.alpha_deg)?;
        let offset_deg = ck.finite(&p("offset_deg"), l.offset_deg)?;
        let (mass, inertia) = self.mass_and_inertia(l)?;
        let motor = self.motor(l)?;
        let limits = self.limits(l)?;
        let collision = self.capsules(&l.capsules)?;
        Ok(Link {
            name: l.name.clone(),
            dh: dh_parameters(d, a, alpha_deg, offset_deg),
            mass,
            com: l.com,
            inertia,
            motor,
            limits,
            collision,
        })
    }

    /// The mass (kg), the centre of mass and the inertia tensor about it
    /// (kg·m², symmetric, positive semi-definite).
    fn mass_and_inertia(&self, l: &FileLink) -> Result<(f64, [[f64; 3]; 3]), RobotFileError> {
        let (ck, p) = (self.ck, |k: &str| self.field(k));
        let mass = ck.nonneg(&p("mass"), l.mass)?;
        for k in 0..3 {
            ck.finite(&format!("{}[{k}]", p("com")), l.com[k])?;
            ck.nonneg(&format!("{}[{k}]", p("inertia")), l.inertia[k])?;
            ck.finite(
                &format!("{}[{k}]", p("inertia_products")),
                l.inertia_products[k],
            )?;
        }
        let [ixx, iyy, izz] = l.inertia;
        let [ixy, ixz, iyz] = l.inertia_products;
        let inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        if !is_psd3(&inertia) {
            return Err(ck.fail(
                p("inertia_products"),
                "the inertia tensor must be positive semi-definite",
            ));
        }
        Ok((mass, inertia))
    }

    /// The motor: rotor inertia (kg·m²), gear ratio (non-zero), viscous and
    /// Coulomb friction (N·m, the negative-speed one ≤ 0).
    fn motor(&self, l: &FileLink) -> Result<Motor, RobotFileError> {
        let (ck, p) = (self.ck, |k: &str| self.field(k));
        let motor_inertia = ck.nonneg(&p("motor_inertia"), l.motor_inertia)?;
        let gear_ratio = ck.finite(&p("gear_ratio"), l.gear_ratio)?;
        if gear_ratio == 0.0 {
            return Err(ck.fail(p("gear_ratio"), "must not be zero"));
        }
        let viscous = ck.nonneg(&p("viscous"), l.viscous)?;
        let tc_pos = ck.nonneg(&format!("{}[0]", p("coulomb")), l.coulomb[0])?;
        let tc_neg = ck.finite(&format!("{}[1]", p("coulomb")), l.coulomb[1])?;
        if tc_neg > 0.0 {
            return Err(ck.fail(
                format!("{}[1]", p("coulomb")),
                format!("Coulomb friction for negative speed must be <= 0, got {tc_neg}"),
            ));
        }
        Ok(Motor {
            inertia: motor_inertia,
            gear_ratio,
            viscous,
            coulomb: [tc_pos, tc_neg],
        })
    }

    /// The joint limits: position (given in degrees, converted inwards), speed
    /// (rad/s, given in rad/s or degrees/s, exactly one of the two) and torque
    /// (N·m).
    fn limits(&self, l: &FileLink) -> Result<JointLimits, RobotFileError> {
        let (ck, p) = (self.ck, |k: &str| self.field(k));
        let lo_deg = ck.finite(&format!("{}[0]", p("q_limits_deg")), l.q_limits_deg[0])?;
        let hi_deg = ck.finite(&format!("{}[1]", p("q_limits_deg")), l.q_limits_deg[1])?;
        if lo_deg >= hi_deg {
            return Err(ck.fail(
                p("q_limits_deg"),
                format!("lower limit {lo_deg} must be below upper limit {hi_deg}"),
            ));
        }
        let qd_max = match (l.qd_limit, l.qd_limit_deg) {
            (Some(v), None) => ck.positive(&p("qd_limit"), v)?,
            (None, Some(v)) => limit_rad(ck.positive(&p("qd_limit_deg"), v)?, false),
            (Some(_), Some(_)) => {
                return Err(ck.fail(p("qd_limit"), "give qd_limit or qd_limit_deg, not both"));
            }
            (None, None) => {
                return Err(ck.fail(p("qd_limit"), "missing (give qd_limit or qd_limit_deg)"));
            }
        };
        let tau_max = ck.positive(&p("tau_limit"), l.tau_limit)?;
        Ok(JointLimits {
            q_min: limit_rad(lo_deg, true),
            q_max: limit_rad(hi_deg, false),
            qd_max,
            tau_max,
        })
    }

    /// The collision capsules (link frame, m): at most [`MAX_CAPSULES`],
    /// finite ends, non-negative radii.
    fn capsules(&self, capsules: &[FileCapsule]) -> Result<Vec<Capsule>, RobotFileError> {
        let (ck, p) = (self.ck, |k: &str| self.field(k));
        if capsules.len() > MAX_CAPSULES {
            return Err(ck.fail(
                p("capsules"),
                format!(
                    "at most {MAX_CAPSULES} capsules per link, got {}",
                    capsules.len()
                ),
            ));
        }
        let mut collision = Vec::with_capacity(capsules.len());
        for (c, cap) in capsules.iter().enumerate() {
            let f = |k: &str| format!("{}[{c}].{k}", p("capsules"));
            for k in 0..3 {
                ck.finite(&format!("{}[{k}]", f("a")), cap.a[k])?;
                ck.finite(&format!("{}[{k}]", f("b")), cap.b[k])?;
            }
            let radius = ck.nonneg(&f("radius"), cap.radius)?;
            collision.push(Capsule {
                a: cap.a,
                b: cap.b,
                radius,
            });
        }
        Ok(collision)
    }
}

/// The DH parameters of a link from its checked values: lengths `d`, `a`
/// (m), angles `alpha_deg`, `offset_deg` (degrees); the twist's sine and
/// cosine exact for multiples of 90° (and then `p*` as exact constants).
fn dh_parameters(d: f64, a: f64, alpha_deg: f64, offset_deg: f64) -> Dh {
    let (sin_alpha, cos_alpha) = sin_cos_deg(alpha_deg);
    let twist = match (sin_alpha.is_point(), sin_alpha.lo(), cos_alpha.lo()) {
        (true, 0.0, 1.0) => Twist::Zero,
        (true, 1.0, 0.0) => Twist::PlusQuarter,
        (true, -1.0, 0.0) => Twist::MinusQuarter,
        (true, 0.0, -1.0) => Twist::Half,
        _ => Twist::General,
    };
    let pstar = [
        Interval::point(a),
        Interval::point(d) * sin_alpha,
        Interval::point(d) * cos_alpha,
    ];
    let pstar_point = (twist != Twist::General).then(|| {
        let (s, c) = (sin_alpha.lo(), cos_alpha.lo());
        [a, d * s, d * c]
    });
    Dh {
        d,
        a,
        alpha: deg_to_rad(alpha_deg).mid(),
        offset: deg_to_rad(offset_deg).mid(),
        sin_alpha,
        cos_alpha,
        twist,
        pstar,
        pstar_point,
    }
}

/// Whether a symmetric 3×3 matrix is positive semi-definite (Sylvester's
/// criterion on all principal minors, with a relative tolerance).
fn is_psd3(m: &[[f64; 3]; 3]) -> bool {
    let scale = m
        .iter()
        .flatten()
        .fold(0.0f64, |a, &x| a.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    let tol = -1e-12 * scale * scale;
    let minor2 = |i: usize, j: usize| m[i][i] * m[j][j] - m[i][j] * m[j][i];
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    (0..3).all(|i| m[i][i] >= 0.0)
        && minor2(0, 1) >= tol
        && minor2(0, 2) >= tol
        && minor2(1, 2) >= tol
        && det >= tol * scale
}
