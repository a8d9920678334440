//! Conversions between the gRPC messages ([`super::proto::v1`]) and the wire
//! types of the REST contract ([`crate::verify`], [`crate::trajectory`],
//! [`super::RobotInfo`]): `From<&T> for pb::T` one way, `TryFrom<pb::T> for
//! T` the other.
//!
//! Every conversion destructures both sides completely (no `..`), so a field
//! added to a message or to a wire type is a compile error here until it is
//! carried across — the messages cannot drift from the JSON contract.
//!
//! The messages mirror the JSON field for field (`docs/contract.md`); where
//! proto3 cannot say what JSON says, the proto file documents the
//! representation: an optional joint vector is a `JointVector` message field
//! (unset = absent), an optional object is a message field, an optional
//! number a proto3 `optional` scalar, a fixed 3-vector a `repeated double` of
//! exactly 3 values.
//!
//! A message converts only as far as the JSON parser would: a missing
//! required message or a 3-vector of the wrong length is an error naming the
//! JSON path of the field, in the JSON parser's words. Everything else (NaN,
//! lengths against the robot, continuity, a candidate with neither
//! trajectory nor stop) passes through unchanged and is the verifier's
//! validation's to reject, so that gRPC and REST reject the same requests
//! with the same fields.
//!
//! By message family:
//! * `fields` — [`ConvertError`] and the helpers: field paths, required and
//!   optional fields, lists, 3-vectors, counts, optional joint vectors;
//! * `trajectory` — `Piece`, `Trajectory`;
//! * `request` — `VerifyRequest`, `MeasuredState`, `StateUncertainty`,
//!   `Candidate`, `Options`;
//! * `human` — `Human`, `LightCurtain`;
//! * `verdict` — `VerifyResponse`, `Verdict`, `Reason`, `TorqueBounds`;
//! * `sets` — `ReachableSet`, `LinkSet`;
//! * `robot_info` — `RobotInfo` and its parts (`JointInfo`,
//!   `ControllerInfo`, `VerifierInfo`, `BrakingConfig`, `TableSummary`);
//! * `drive` — the controller's `TorqueFilter` and `DriveMeasurement`;
//! * `tests` — round trips and refusals.

mod drive;
mod fields;
mod human;
mod request;
mod robot_info;
mod sets;
mod trajectory;
mod verdict;

pub use fields::ConvertError;

#[cfg(test)]
mod tests;
