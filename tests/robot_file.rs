//! The robot file: the built-in PUMA 560 loads with the published parameters,
//! and every kind of bad file is refused with a message naming the field.

use reachguard::robot::{
    ControlLaw, PUMA560_TOML, RobotFileError, RobotModel, TorqueFilter, VelocityEstimate,
};

#[test]
fn builtin_puma560_has_the_published_parameters() {
    let m = RobotModel::puma560();
    assert_eq!(m.dof(), 6);
    assert_eq!(m.gravity, [0.0, 0.0, -9.81]);
    assert!(!m.friction);
    assert_eq!(m.controller.law, ControlLaw::Pd);
    assert_eq!(m.controller.kp, vec![5.0; 6]);
    assert_eq!(m.controller.kv, vec![60.0; 6]);
    assert_eq!(
        m.controller.model_error,
        vec![0.09, 0.1, 0.08, 0.02, 0.02, 0.02]
    );
    let l2 = &m.links[1];
    assert_eq!((l2.dh.a, l2.dh.d, l2.mass), (0.4318, 0.0, 17.4));
    assert_eq!(l2.com, [-0.3638, 0.006, 0.2275]);
    assert_eq!(l2.motor.gear_ratio, 107.815);
    // twists of ±90° are exact
    assert_eq!(m.links[0].dh.cos_alpha.hi(), 0.0);
    assert_eq!(m.links[0].dh.sin_alpha.lo(), 1.0);
    // limits converted to rad, rounded inwards
    let l1 = &m.links[0].limits;
    assert!(l1.q_max <= 160f64.to_radians() + 1e-15 && l1.q_max > 160f64.to_radians() - 1e-14);
    assert!(l1.qd_max <= std::f64::consts::FRAC_PI_2);
    assert!((l1.qd_max - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    let taus: Vec<f64> = m.links.iter().map(|l| l.limits.tau_max).collect();
    assert_eq!(taus, vec![90.0, 100.0, 80.0, 20.0, 20.0, 20.0]);
    // the upper arm's capsules sit beside the DH line, where its mass is
    assert_eq!(m.links[1].collision.len(), 4);
    assert!(
        m.links[1]
            .collision
            .iter()
            .all(|c| c.a[2] == 0.225 && c.b[2] == 0.225)
    );
    assert_eq!(m.links[5].collision[0].b, [0.0, 0.0, 0.13]);
    // the controller: the paper's 4 ms minor cycle and the encoder error
    assert_eq!(m.controller.sample_time, 0.004);
    assert_eq!(m.controller.measurement_error.q, vec![1e-5; 6]);
    assert_eq!(m.controller.measurement_error.qd, vec![1e-4; 6]);
    // the drive of the paper's simulation: no delay, its clock aligned with
    // the major cycle, no filter, a declared velocity bound with its source
    assert_eq!(m.controller.delay, 0);
    assert!(m.controller.synchronised);
    assert_eq!(m.controller.filter, TorqueFilter::None);
    assert_eq!(m.controller.measurement.encoder_resolution, vec![1e-5; 6]);
    match &m.controller.measurement.velocity {
        VelocityEstimate::Declared { error, source } => {
            assert_eq!(error, &vec![1e-4; 6]);
            assert!(source.contains("paper"), "{source}");
        }
        other => panic!("{other:?}"),
    }
}

/// The PUMA file with its `[controller]` drive keys edited by `edit`.
fn drive(edit: impl Fn(&str) -> String) -> Result<RobotModel, RobotFileError> {
    RobotModel::from_toml_str(&edit(PUMA560_TOML), "drive.toml")
}

#[test]
fn the_drive_is_stated_key_by_key_and_its_measurement_error_derived() {
    // every drive key is required: an assumption is never a default
    for key in ["delay = 0", "synchronised = true", "filter = \"none\""] {
        let name = key.split(' ').next().unwrap();
        let err = drive(|t| t.replace(key, "")).unwrap_err().to_string();
        assert!(err.contains(&format!("missing field `{name}`")), "{err}");
    }
    let err = drive(|t| {
        t.replace(
            "velocity.declared.error = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]   # rad/s\n",
            "",
        )
    })
    .unwrap_err()
    .to_string();
    assert!(err.contains("error"), "{err}");
    // an older file's key says what replaced it
    let err = drive(|t| {
        t.replace(
            "filter = \"none\"",
            "filter = \"none\"\nmeasurement_error = { q = [1e-5], qd = [1e-4] }",
        )
    })
    .unwrap_err();
    assert_eq!(err.field(), Some("controller.measurement_error"));
    assert!(
        err.to_string().contains("[controller.measurement]"),
        "{err}"
    );
    // the timing and the filter read as written (the verifier refuses what it
    // does not model; the file only describes the drive)
    let m = drive(|t| {
        t.replace("delay = 0", "delay = 1")
            .replace("synchronised = true", "synchronised = false")
            .replace(
                "filter = \"none\"",
                "filter = { first_order = { time_constant = 0.002 } }",
            )
    })
    .unwrap();
    assert_eq!(m.controller.delay, 1);
    assert!(!m.controller.synchronised);
    assert_eq!(
        m.controller.filter,
        TorqueFilter::FirstOrder {
            time_constant: 0.002
        }
    );
    // a backward difference: the quantisation of two readings, 2r/T_s
    let backward =
        |t: &str| {
            t.replace(
            "velocity.declared.error = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]   # rad/s\n",
            "",
        )
        .replace(
            "velocity.declared.source = ",
            "velocity = \"backward_difference\"\n# ",
        )
        .replace(
            "[state_uncertainty]           # default",
            "[state_uncertainty]           # default\nqd = [6e-3, 6e-3, 6e-3, 6e-3, 6e-3, 6e-3]\n#",
        )
        .replace("qd = [1e-4, 1e-4, 1e-4, 1e-4, 1e-4, 1e-4]   # rad/s (velocity", "# (velocity")
        };
    let m = drive(backward).unwrap();
    assert_eq!(
        m.controller.measurement.velocity,
        VelocityEstimate::BackwardDifference
    );
    for &e in &m.controller.measurement_error.qd {
        assert!(
            (2e-5 / 0.004..=2e-5 / 0.004 * (1.0 + 1e-15)).contains(&e),
            "{e}"
        );
    }
}

#[test]
fn a_drive_that_cannot_be_is_refused_by_key() {
    let refused_at = |edit: &dyn Fn(&str) -> String| {
        drive(edit)
            .unwrap_err()
            .field()
            .map(str::to_string)
            .unwrap_or_default()
    };
    let continuous = |t: &str| t.replace("sample_time = 0.004", "sample_time = 0.0");
    assert_eq!(
        refused_at(&|t| continuous(t).replace("delay = 0", "delay = 2")),
        "controller.delay"
    );
    assert_eq!(
        refused_at(&|t| continuous(t).replace("synchronised = true", "synchronised = false")),
        "controller.synchronised"
    );
    assert_eq!(
        refused_at(&|t| {
            t.replace(
                "filter = \"none\"",
                "filter = { first_order = { time_constant = -0.002 } }",
            )
        }),
        "controller.filter.first_order.time_constant"
    );
    assert_eq!(
        refused_at(&|t| t.replace("source = \"assumed", "source = \" \" # \"assumed")),
        "controller.measurement.velocity.declared.source"
    );
    // the floor of a request's state is no better than the drive's own
    assert_eq!(
        refused_at(&|t| {
            t.replace(
                "encoder_resolution = [1e-5, 1e-5, 1e-5,",
                "encoder_resolution = [1e-5, 1e-5, 2e-5,",
            )
        }),
        "state_uncertainty.q[2]"
    );
}

#[test]
fn the_shipped_file_is_the_builtin() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/config/robots/puma560.toml");
    let from_disk = RobotModel::from_file(path).unwrap();
    assert_eq!(from_disk, RobotModel::puma560());
}

/// Applies `edit` to the PUMA file and expects a refusal naming `field`
/// (or, for parse errors, a message containing `field`).
fn refused(edit: impl Fn(&str) -> String, field: &str) {
    let text = edit(PUMA560_TOML);
    assert!(text != PUMA560_TOML, "the edit for {field} changed nothing");
    let err = RobotModel::from_toml_str(&text, "test.toml").unwrap_err();
    let msg = err.to_string();
    match &err {
        RobotFileError::Invalid { field: f, .. } => assert_eq!(f, field, "{msg}"),
        RobotFileError::Parse { .. } => assert!(msg.contains(field), "{msg} lacks {field}"),
        RobotFileError::Io { .. } => panic!("unexpected {msg}"),
    }
    assert!(msg.contains("test.toml"), "{msg}");
}

/// Replaces the `nth` occurrence (0-based) of `from` by `to`.
fn nth(text: &str, from: &str, to: &str, n: usize) -> String {
    let mut idx = 0;
    let mut start = 0;
    while let Some(p) = text[start..].find(from) {
        if idx == n {
            let at = start + p;
            return format!("{}{}{}", &text[..at], to, &text[at + from.len()..]);
        }
        idx += 1;
        start += p + from.len();
    }
    text.to_string()
}

#[test]
fn bad_files_are_refused_with_the_field_named() {
    refused(|t| t.replace("mass = 17.4", "mass = -17.4"), "link[1].mass");
    refused(|t| t.replace("mass = 4.8", "mass = nan"), "link[2].mass");
    refused(|t| t.replace("d = 0.4318", "d = inf"), "link[3].d");
    refused(
        |t| t.replace("gear_ratio = 107.815", "gear_ratio = 0.0"),
        "link[1].gear_ratio",
    );
    refused(
        |t| {
            t.replace(
                "q_limits_deg = [-45.0, 225.0]",
                "q_limits_deg = [225.0, -45.0]",
            )
        },
        "link[1].q_limits_deg",
    );
    refused(
        |t| nth(t, "qd_limit_deg = 90.0", "qd_limit_deg = -1.0", 2),
        "link[2].qd_limit_deg",
    );
    refused(
        |t| nth(t, "qd_limit_deg = 90.0\n", "", 3),
        "link[4].qd_limit",
    );
    refused(
        |t| {
            nth(
                t,
                "qd_limit_deg = 90.0",
                "qd_limit_deg = 90.0\nqd_limit = 1.0",
                0,
            )
        },
        "link[0].qd_limit",
    );
    refused(
        |t| t.replace("tau_limit = 80.0", "tau_limit = 0.0"),
        "link[2].tau_limit",
    );
    refused(
        |t| t.replace("radius = 0.08", "radius = -0.08"),
        "link[3].capsules[0].radius",
    );
    refused(
        |t| t.replace("b = [0.0, 0.0052, 0.39]", "b = [0.0, nan, 0.39]"),
        "link[2].capsules[1].b[1]",
    );
    refused(
        |t| t.replace("sample_time = 0.004", "sample_time = -0.004"),
        "controller.sample_time",
    );
    // Kv·T_s = 60 · 0.01 > 0.5: the sampled-data bound would be useless
    refused(
        |t| t.replace("sample_time = 0.004", "sample_time = 0.01"),
        "controller.sample_time",
    );
    refused(
        |t| {
            t.replace(
                "velocity.declared.error = [1e-4, 1e-4, 1e-4,",
                "velocity.declared.error = [1e-4, 1e-4, -1e-4,",
            )
        },
        "controller.measurement.velocity.declared.error[2]",
    );
    // required: a robot file states how its drive runs the law
    refused(|t| t.replace("sample_time = 0.004", ""), "sample_time");
    refused(
        |t| {
            t.replace(
                "inertia = [0.13, 0.524, 0.539]",
                "inertia = [0.13, -0.524, 0.539]",
            )
        },
        "link[1].inertia[1]",
    );
    refused(
        |t| {
            t.replace(
                "inertia = [0.13, 0.524, 0.539]",
                "inertia = [0.13, 0.524, 0.539]\ninertia_products = [1.0, 0.0, 0.0]",
            )
        },
        "link[1].inertia_products",
    );
    refused(
        |t| t.replace("coulomb = [0.126, -0.071]", "coulomb = [0.126, 0.071]"),
        "link[1].coulomb[1]",
    );
    refused(
        |t| t.replace("kp = [5.0, 5.0, 5.0, 5.0, 5.0, 5.0]", "kp = [5.0, 5.0]"),
        "controller.kp",
    );
    refused(
        |t| t.replace("kv = [60.0, 60.0,", "kv = [60.0, -60.0,"),
        "controller.kv[1]",
    );
    refused(
        |t| t.replace("model_error = [0.09,", "model_error = [-0.09,"),
        "controller.model_error[0]",
    );
    refused(
        |t| t.replace("law = \"pd\"", "law = \"pid\""),
        "controller.ki",
    );
    refused(
        |t| {
            t.replace(
                "law = \"pd\"",
                "law = \"pid\"\nki = [1.0, 1.0, 1.0, 1.0, 1.0, 400.0]",
            )
        },
        "controller.ki[5]",
    );
    refused(
        |t| {
            t.replace(
                "kv = [60.0",
                "ki = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]\nkv = [60.0",
            )
        },
        "controller.ki",
    );
    refused(
        |t| {
            t.replace(
                "encoder_resolution = [1e-5, 1e-5,",
                "encoder_resolution = [1e-5, -1e-5,",
            )
        },
        "controller.measurement.encoder_resolution[1]",
    );
    refused(
        |t| nth(t, "q = [1e-5, 1e-5,", "q = [1e-5, -1e-5,", 0),
        "state_uncertainty.q[1]",
    );
    refused(
        |t| t.replace("gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, nan, -9.81]"),
        "gravity[1]",
    );
    refused(|t| t.replace("name = \"PUMA 560\"", "name = \" \""), "name");
    // schema errors: the parser names the key
    refused(|t| t.replace("mass = 17.4", "mas = 17.4"), "mas");
    refused(|t| t.replace("law = \"pd\"", "law = \"pdq\""), "pdq");
    refused(
        |t| t.replace("tau_limit = 90.0", "tau_limit = \"ninety\""),
        "tau_limit",
    );
    refused(|t| t.replace("gravity = [0.0, 0.0, -9.81]", ""), "gravity");
}

#[test]
fn a_massless_chain_is_refused() {
    // no mass, no inertia and no rotor anywhere: H is singular
    let mut text = String::new();
    for line in PUMA560_TOML.lines() {
        let l = if line.starts_with("mass =") {
            "mass = 0.0".to_string()
        } else if line.starts_with("inertia =") {
            "inertia = [0.0, 0.0, 0.0]".to_string()
        } else if line.starts_with("motor_inertia =") {
            "motor_inertia = 0.0".to_string()
        } else {
            line.to_string()
        };
        text.push_str(&l);
        text.push('\n');
    }
    let err = RobotModel::from_toml_str(&text, "massless.toml").unwrap_err();
    assert_eq!(err.field(), Some("link"));
    assert!(err.to_string().contains("positive definite"), "{err}");
}

#[test]
fn no_links_and_missing_files_are_refused() {
    let head: String = PUMA560_TOML.split("[[link]]").next().unwrap().to_string();
    let err = RobotModel::from_toml_str(&head, "nolinks.toml").unwrap_err();
    assert!(err.to_string().contains("link"), "{err}");
    let err = RobotModel::from_file("/nonexistent/robot.toml").unwrap_err();
    assert!(matches!(err, RobotFileError::Io { .. }));
    assert!(err.to_string().contains("/nonexistent/robot.toml"));
}

#[test]
fn non_right_angle_twists_are_enclosed() {
    let text = PUMA560_TOML.replacen("alpha_deg = 0.0", "alpha_deg = 30.0", 1);
    let m = RobotModel::from_toml_str(&text, "tilted.toml").unwrap();
    let dh = &m.links[1].dh;
    assert!(dh.sin_alpha.contains(0.5) || (dh.sin_alpha.mid() - 0.5).abs() < 1e-15);
    assert!(dh.sin_alpha.width() < 1e-14 && dh.cos_alpha.contains(30f64.to_radians().cos()));
}
