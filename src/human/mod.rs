//! Reachable sets of the human.
//!
//! * `light_curtain` — the human behind light curtains (paper eq. 7): a union of
//!   half-spaces that grows towards the robot at the human's maximum speed.
//!
//! Articulated human models (keypoints and capsules, `docs/design.md`) come later.

mod light_curtain;

pub use light_curtain::{HumanError, LightCurtain, LightCurtains, NORMAL_TOLERANCE};
