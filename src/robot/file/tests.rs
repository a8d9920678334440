//! Unit tests of the robot file's checks: with several bad values, the one
//! reported is the first in the order of the file (header, links in order,
//! within a link its DH values, inertia, motor, limits, capsules, then the
//! controller and the state uncertainty), with its message word for word.

use super::{PUMA560_TOML, RobotFileError};
use crate::robot::RobotModel;

/// The full message of the refusal of the PUMA file with `edits` applied
/// (each `(from, to)` replaces a text that occurs once).
fn refusal(edits: &[(&str, &str)]) -> String {
    let mut text = PUMA560_TOML.to_string();
    for (from, to) in edits {
        assert_eq!(text.matches(from).count(), 1, "{from} is not unique");
        text = text.replace(from, to);
    }
    let err = RobotModel::from_toml_str(&text, "test.toml").unwrap_err();
    assert!(matches!(err, RobotFileError::Invalid { .. }), "{err}");
    err.to_string()
}

#[test]
fn the_first_bad_value_in_file_order_is_reported_word_for_word() {
    let bad_gravity = ("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, nan, -9.81]");
    let bad_name = ("name = \"PUMA 560\"", "name = \" \"");
    let bad_mass_1 = ("mass = 17.4", "mass = -17.4");
    let bad_coulomb_1 = ("coulomb = [0.126, -0.071]", "coulomb = [0.126, 0.071]");
    let bad_limits_1 = (
        "q_limits_deg = [-45.0, 225.0]",
        "q_limits_deg = [225.0, -45.0]",
    );
    let bad_tau_2 = ("tau_limit = 80.0", "tau_limit = 0.0");
    let bad_capsule_2 = ("b = [0.0, 0.0052, 0.39]", "b = [0.0, nan, 0.39]");
    let bad_radius_3 = ("radius = 0.08", "radius = -0.08");
    let bad_kv = ("kv = [60.0, 60.0,", "kv = [60.0, -60.0,");
    let bad_cycle = ("sample_time = 0.004", "sample_time = 0.01");
    let bad_continuous = ("sample_time = 0.004", "sample_time = 0.0");
    let bad_delay = ("delay = 0", "delay = 1");
    let bad_measurement = (
        "velocity.declared.error = [1e-4, 1e-4, 1e-4,",
        "velocity.declared.error = [1e-4, 1e-4, -1e-4,",
    );
    let bad_floor = (
        "encoder_resolution = [1e-5, 1e-5, 1e-5, 1e-5,",
        "encoder_resolution = [1e-5, 1e-5, 1e-5, 2e-5,",
    );
    let bad_state = (
        "qd = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]   #",
        "qd = [1e-4, -1e-4, 1e-4, 1e-4, 1e-4, 1e-4]   #",
    );
    let cases: [(&[(&str, &str)], &str); 12] = [
        (&[bad_gravity, bad_name], "name: must not be empty"),
        (
            &[bad_mass_1, bad_gravity],
            "gravity[1]: must be a finite number, got NaN",
        ),
        (
            &[bad_tau_2, bad_mass_1],
            "link[1].mass: must be finite and >= 0, got -17.4",
        ),
        (
            &[bad_limits_1, bad_coulomb_1],
            "link[1].coulomb[1]: Coulomb friction for negative speed must be <= 0, got 0.071",
        ),
        (
            &[bad_tau_2, bad_limits_1],
            "link[1].q_limits_deg: lower limit 225 must be below upper limit -45",
        ),
        (
            &[bad_capsule_2, bad_tau_2],
            "link[2].tau_limit: must be finite and > 0, got 0",
        ),
        (
            &[bad_kv, bad_capsule_2],
            "link[2].capsules[1].b[1]: must be a finite number, got NaN",
        ),
        (
            &[bad_cycle, bad_kv, bad_radius_3],
            "link[3].capsules[0].radius: must be finite and >= 0, got -0.08",
        ),
        (
            &[bad_measurement, bad_cycle],
            "controller.sample_time: too long for kv[0] = 60: need kv·sample_time <= 0.5, \
             got 0.6",
        ),
        (
            &[bad_measurement, bad_continuous, bad_delay],
            "controller.delay: must be 0 for a continuous law (sample_time = 0), got 1",
        ),
        (
            &[bad_state, bad_measurement],
            "controller.measurement.velocity.declared.error[2]: must be finite and >= 0, \
             got -0.0001",
        ),
        (
            &[bad_floor],
            "state_uncertainty.q[3]: must be at least the drive's measurement error 0.00002 \
             rad (from [controller.measurement]), got 0.00001",
        ),
    ];
    for (edits, expected) in cases {
        assert_eq!(refusal(edits), format!("robot file test.toml: {expected}"));
    }
    assert_eq!(
        refusal(&[bad_state]),
        "robot file test.toml: state_uncertainty.qd[1]: must be finite and >= 0, got -0.0001"
    );
}
