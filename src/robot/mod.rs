//! Robot.
