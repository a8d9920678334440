//! What of the drive the verifier's proof covers (`docs/contract.md` "What
//! the drive must do", `docs/maths.md` §3): the sets are sound for a drive
//! that applies each torque at the sample it is computed from (`delay = 0`),
//! unfiltered, from a measurement within a static bound. A robot file that
//! describes any other drive is refused when the verifier is built — never
//! verified as if it were this one. The request's side of the same contract
//! (the sample phase) is checked by `validate`.

use super::verifier::VerifierSetupError;
use crate::robot::{Controller, TorqueFilter, VelocityEstimate};

/// Refuses a drive the proof does not cover yet, naming the robot-file key.
pub fn check_drive_modelled(ctl: &Controller) -> Result<(), VerifierSetupError> {
    let refuse = |field: &str, what: String| {
        Err(VerifierSetupError::DriveNotModelled {
            field: field.to_string(),
            message: format!(
                "{what}: not modelled by this verifier yet, so it verifies nothing for it"
            ),
        })
    };
    if ctl.delay != 0 {
        return refuse(
            "controller.delay",
            format!(
                "{} samples between a measurement and its torque (only 0 is modelled)",
                ctl.delay
            ),
        );
    }
    if let TorqueFilter::FirstOrder { time_constant } = ctl.filter {
        return refuse(
            "controller.filter",
            format!("a first-order torque filter (time constant {time_constant} s)"),
        );
    }
    if ctl.measurement.velocity == VelocityEstimate::BackwardDifference {
        return refuse(
            "controller.measurement.velocity",
            "a backward-difference velocity (its lag T_s·|q̈|/2 depends on the motion)".to_string(),
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::RobotModel;

    fn refused_key(edit: impl FnOnce(&mut Controller)) -> String {
        let mut ctl = RobotModel::puma560().controller;
        edit(&mut ctl);
        match check_drive_modelled(&ctl) {
            Err(VerifierSetupError::DriveNotModelled { field, message }) => {
                assert!(message.contains("not modelled"), "{message}");
                field
            }
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn the_paper_drive_is_modelled() {
        assert_eq!(
            check_drive_modelled(&RobotModel::puma560().controller),
            Ok(())
        );
    }

    #[test]
    fn a_delay_a_filter_and_an_estimated_velocity_are_refused_by_key() {
        assert_eq!(refused_key(|c| c.delay = 1), "controller.delay");
        assert_eq!(
            refused_key(|c| c.filter = TorqueFilter::FirstOrder {
                time_constant: 0.002
            }),
            "controller.filter"
        );
        assert_eq!(
            refused_key(|c| c.measurement.velocity = VelocityEstimate::BackwardDifference),
            "controller.measurement.velocity"
        );
    }

    #[test]
    fn an_unsynchronised_drive_is_modelled_at_phase_zero() {
        // the phase is the request's to state (validate), not the file's
        let mut ctl = RobotModel::puma560().controller;
        ctl.synchronised = false;
        assert_eq!(check_drive_modelled(&ctl), Ok(()));
    }
}
