//! The simulated person: a body of capsules (legs and torso, head, one arm)
//! that walks along the normal of a light curtain, reaches through it, stands
//! and leaves, following a script of keyframes interpolated linearly. The
//! script is refused when any point of the body would move faster than the
//! speed bound the verifier is told (`v_max`): the human the simulator plays
//! must be one the verifier's assumptions cover (`docs/design.md` §7, item 5).
//!
//! Coordinates: `depth` is the distance along the curtain normal `n` (pointing
//! from the robot towards the person), so the curtain plane is
//! `depth = offset`; `lateral` runs along `up × n`; heights are base-frame `z`.

use serde::{Deserialize, Serialize};

use crate::geometry::P3;
use reachguard::robot::Capsule;

/// Height of the shoulder joint, m.
pub const SHOULDER_Z: f64 = 1.35;
/// Radius of the legs-and-torso capsule, m.
pub const TORSO_RADIUS: f64 = 0.17;
/// Radius of the arm capsule, m.
pub const ARM_RADIUS: f64 = 0.05;
/// Longest arm (shoulder to hand centre), m.
pub const ARM_LENGTH: f64 = 0.75;

/// One keyframe of a person's script.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Keyframe {
    /// Time after the trajectory's start, s.
    pub t: f64,
    /// Depth of the torso's axis along the curtain normal, m.
    pub torso: f64,
    /// How far the hand is ahead of the torso axis towards the robot, m (≥ 0).
    pub reach: f64,
    /// Height of the hand, m.
    pub hand_z: f64,
}

/// A person's script.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Script {
    /// Name the trajectory pairs refer to.
    pub name: String,
    /// What the person does, for the report.
    #[serde(default)]
    pub description: String,
    /// Lateral position of the person, m.
    #[serde(default)]
    pub lateral: f64,
    /// Keyframes in increasing time.
    pub keyframes: Vec<Keyframe>,
}

/// Why a script was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct ScriptError {
    /// The offending field, e.g. `script[2].keyframes[3]`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl Script {
    /// Checks the keyframes (finite, times increasing, arm within reach) and
    /// that no point of the body moves faster than `v_max` (m/s). `field`
    /// prefixes the names in errors.
    pub fn validate(&self, v_max: f64, field: &str) -> Result<(), ScriptError> {
        let err = |k: usize, message: String| {
            Err(ScriptError {
                field: format!("{field}.keyframes[{k}]"),
                message,
            })
        };
        if self.keyframes.is_empty() {
            return Err(ScriptError {
                field: format!("{field}.keyframes"),
                message: "needs at least one keyframe".into(),
            });
        }
        if !self.lateral.is_finite() {
            return Err(ScriptError {
                field: format!("{field}.lateral"),
                message: "must be finite".into(),
            });
        }
        for (k, f) in self.keyframes.iter().enumerate() {
            if ![f.t, f.torso, f.reach, f.hand_z]
                .iter()
                .all(|x| x.is_finite())
            {
                return err(k, "every value must be finite".into());
            }
            if f.reach < 0.0 {
                return err(k, format!("reach must be >= 0 m, got {}", f.reach));
            }
            let arm = (f.reach * f.reach + (SHOULDER_Z - f.hand_z).powi(2)).sqrt();
            if arm > ARM_LENGTH {
                return err(
                    k,
                    format!(
                        "the hand is {arm:.3} m from the shoulder, beyond the arm's {ARM_LENGTH} m"
                    ),
                );
            }
            if k > 0 {
                let p = self.keyframes[k - 1];
                let dt = f.t - p.t;
                if dt <= 0.0 {
                    return err(k, format!("t = {} must be after the previous {}", f.t, p.t));
                }
                let torso = (f.torso - p.torso).abs() / dt;
                let hand_depth = (f.torso - f.reach) - (p.torso - p.reach);
                let hand = hand_depth.hypot(f.hand_z - p.hand_z) / dt;
                // the arm's points move at most as fast as its ends (linear
                // interpolation of a segment between two affine motions)
                let fastest = torso.max(hand);
                if fastest > v_max {
                    return err(
                        k,
                        format!(
                            "a body part moves at {fastest:.3} m/s from the previous keyframe, faster than v_max = {v_max} m/s"
                        ),
                    );
                }
            }
        }
        Ok(())
    }

    /// The pose at time `t` (s): keyframes interpolated linearly, held
    /// before the first and after the last.
    pub fn pose(&self, t: f64) -> Keyframe {
        let k = &self.keyframes;
        if t <= k[0].t {
            return k[0];
        }
        for w in k.windows(2) {
            if t <= w[1].t {
                let s = (t - w[0].t) / (w[1].t - w[0].t);
                let lerp = |a: f64, b: f64| a + s * (b - a);
                return Keyframe {
                    t,
                    torso: lerp(w[0].torso, w[1].torso),
                    reach: lerp(w[0].reach, w[1].reach),
                    hand_z: lerp(w[0].hand_z, w[1].hand_z),
                };
            }
        }
        *k.last().expect("validated: at least one keyframe")
    }

    /// The time of the last keyframe, s.
    pub fn end(&self) -> f64 {
        self.keyframes.last().map_or(0.0, |k| k.t)
    }
}

/// The person's body in the base frame at a pose: legs and torso, head, arm.
pub fn body(pose: &Keyframe, lateral: f64, normal: P3) -> [Capsule; 3] {
    // n horizontal (checked when the scenario loads); l = up × n
    let l = [-normal[1], normal[0], 0.0];
    let at = |depth: f64, z: f64| -> P3 {
        [
            depth * normal[0] + lateral * l[0],
            depth * normal[1] + lateral * l[1],
            z,
        ]
    };
    [
        Capsule {
            a: at(pose.torso, 0.15),
            b: at(pose.torso, 1.45),
            radius: TORSO_RADIUS,
        },
        Capsule {
            a: at(pose.torso, 1.65),
            b: at(pose.torso, 1.65),
            radius: 0.12,
        },
        Capsule {
            a: at(pose.torso, SHOULDER_Z),
            b: at(pose.torso - pose.reach, pose.hand_z),
            radius: ARM_RADIUS,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::min_along;

    fn script(frames: &[(f64, f64, f64, f64)]) -> Script {
        Script {
            name: "s".into(),
            description: String::new(),
            lateral: 0.0,
            keyframes: frames
                .iter()
                .map(|&(t, torso, reach, hand_z)| Keyframe {
                    t,
                    torso,
                    reach,
                    hand_z,
                })
                .collect(),
        }
    }

    #[test]
    fn a_script_faster_than_v_max_is_refused_naming_the_keyframe() {
        let ok = script(&[
            (0.0, 3.0, 0.0, 0.9),
            (1.0, 1.5, 0.0, 0.9),
            (1.5, 1.5, 0.6, 1.2),
        ]);
        assert_eq!(ok.validate(2.0, "script[0]"), Ok(()));
        // the hand: 0.6 m of reach plus 0.5 m of walking in 0.5 s = 2.2 m/s
        let fast = script(&[(0.0, 2.0, 0.0, 0.9), (0.5, 1.5, 0.6, 0.9)]);
        let e = fast.validate(2.0, "script[1]").unwrap_err();
        assert_eq!(e.field, "script[1].keyframes[1]");
        assert!(e.message.contains("faster than v_max"), "{e}");
        let long_arm = script(&[(0.0, 1.0, 0.74, 0.6)]);
        assert!(long_arm.validate(2.0, "s").is_err());
        let backwards = script(&[(1.0, 1.0, 0.0, 0.9), (1.0, 1.0, 0.0, 0.9)]);
        assert!(
            backwards
                .validate(2.0, "s")
                .unwrap_err()
                .message
                .contains("after")
        );
    }

    #[test]
    fn poses_interpolate_and_hold_and_the_body_is_where_the_script_says() {
        let s = script(&[(1.0, 3.0, 0.0, 0.9), (2.0, 1.0, 0.4, 1.1)]);
        assert_eq!(s.pose(0.0).torso, 3.0);
        assert!((s.pose(1.5).torso - 2.0).abs() < 1e-12);
        assert_eq!(s.pose(9.0).reach, 0.4);
        let b = body(&s.pose(2.0), 0.0, [1.0, 0.0, 0.0]);
        // the hand's surface is the body's nearest point to the robot
        let nearest = b
            .iter()
            .map(|c| min_along(c, [1.0, 0.0, 0.0]))
            .fold(f64::INFINITY, f64::min);
        assert!(
            (nearest - (1.0 - 0.4 - ARM_RADIUS)).abs() < 1e-12,
            "{nearest}"
        );
    }
}
