//! Loading a robot file: a TOML description of a serial arm, parsed, checked
//! and turned into a [`RobotModel`] (`docs/design.md` §2, §3 `src/robot/`).
//!
//! Keys carry their unit in the name where it is not SI (`alpha_deg`,
//! `q_limits_deg`, `qd_limit_deg`); everything else is SI (m, kg, kg·m², N·m,
//! rad/s). Unknown keys are rejected. Every value is checked (finite, signs,
//! ordering, lengths equal to the number of links, a positive-definite
//! inertia matrix) and an error names the offending field, e.g.
//! `link[2].mass: must be finite and >= 0, got -1`. See
//! `config/robots/puma560.toml` for a documented example.
//!
//! The checks run in the order of the file — the header (links, name,
//! gravity), each link (`link.rs`), the controller and the state uncertainty
//! (`controller.rs`; the state uncertainty at least the drive's measurement
//! error) — and the first failure is the error; then the
//! joint-space inertia matrix must be positive definite.

use std::path::Path;

use super::check::Check;
use super::controller::{controller, state_uncertainty};
use super::error::RobotFileError;
use super::link::LinkCheck;
use super::schema::FileRobot;
use crate::robot::{RobotModel, StateUncertainty, fnv1a64};

/// The largest number of joints a robot file may declare.
pub const MAX_DOF: usize = 16;

impl RobotModel {
    /// Parses and validates a robot file's text. `origin` names the file in
    /// error messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<RobotModel, RobotFileError> {
        let file: FileRobot = toml::from_str(text).map_err(|e| RobotFileError::Parse {
            origin: origin.to_string(),
            message: e.to_string().trim_end().to_string(),
        })?;
        let mut model = validate(file, origin)?;
        model.source_hash = fnv1a64(text.as_bytes());
        check_inertia_definite(&model, origin)?;
        Ok(model)
    }

    /// Reads, parses and validates a robot file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<RobotModel, RobotFileError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| RobotFileError::Io {
            path: path.display().to_string(),
            source,
        })?;
        RobotModel::from_toml_str(&text, &path.display().to_string())
    }

    /// The built-in PUMA 560 (`config/robots/puma560.toml`, compiled in):
    /// Corke & Armstrong-Hélouvy parameters, the paper's limits, gains and
    /// model error, friction off.
    pub fn puma560() -> RobotModel {
        RobotModel::from_toml_str(PUMA560_TOML, "<built-in puma560>")
            .expect("the built-in PUMA 560 robot file is valid (checked by tests)")
    }
}

/// The text of the built-in PUMA 560 robot file.
pub const PUMA560_TOML: &str = include_str!("../../../config/robots/puma560.toml");

/// The model `f` describes, every value checked in the order of the file
/// (the first failure is the error, named by its field); `origin` names the
/// file in the error.
fn validate(f: FileRobot, origin: &str) -> Result<RobotModel, RobotFileError> {
    let ck = Check { origin };
    let n = check_header(&ck, &f)?;
    let mut links = Vec::with_capacity(n);
    for (i, l) in f.link.iter().enumerate() {
        links.push(LinkCheck { ck: &ck, index: i }.link(l)?);
    }
    let controller = controller(&ck, &f.controller, n)?;
    let state_uncertainty = state_uncertainty(&ck, "state_uncertainty", &f.state_uncertainty, n)?;
    at_least_the_drive_sees(&ck, &state_uncertainty, &controller.measurement_error)?;
    Ok(RobotModel {
        name: f.name,
        links,
        gravity: f.gravity,
        friction: f.friction,
        controller,
        state_uncertainty,
        source_hash: 0,
    })
}

/// `[state_uncertainty]`, the floor of a request's state uncertainty, at
/// least the error of the state the drive's law sees (`measurement`) per
/// joint: a request's state is read from the same encoders and estimator, so
/// it is no better than the drive's own.
fn at_least_the_drive_sees(
    ck: &Check<'_>,
    floor: &StateUncertainty,
    measurement: &StateUncertainty,
) -> Result<(), RobotFileError> {
    for (name, given, least, unit) in [
        ("q", &floor.q, &measurement.q, "rad"),
        ("qd", &floor.qd, &measurement.qd, "rad/s"),
    ] {
        if let Some(j) = (0..given.len()).find(|&j| given[j] < least[j]) {
            return Err(ck.fail(
                format!("state_uncertainty.{name}[{j}]"),
                format!(
                    "must be at least the drive's measurement error {} {unit} \
                     (from [controller.measurement]), got {}",
                    least[j], given[j]
                ),
            ));
        }
    }
    Ok(())
}

/// The number of links (1 to [`MAX_DOF`]), after the name (not empty) and
/// gravity (finite, m/s²) are checked.
fn check_header(ck: &Check<'_>, f: &FileRobot) -> Result<usize, RobotFileError> {
    let n = f.link.len();
    if n == 0 || n > MAX_DOF {
        return Err(ck.fail("link", format!("must list 1 to {MAX_DOF} links, got {n}")));
    }
    if f.name.trim().is_empty() {
        return Err(ck.fail("name", "must not be empty"));
    }
    for (i, g) in f.gravity.iter().enumerate() {
        ck.finite(&format!("gravity[{i}]"), *g)?;
    }
    Ok(n)
}

/// The joint-space inertia matrix must be positive definite for the
/// computed-torque law (and `H⁻¹` in eq. 4) to exist: check it at the centre
/// and the corners of the joint box's mid-plane, where a massless chain shows.
fn check_inertia_definite(model: &RobotModel, origin: &str) -> Result<(), RobotFileError> {
    let n = model.dof();
    let mut data = crate::robot::Data::<f64>::new(model);
    let mid: Vec<f64> = model
        .links
        .iter()
        .map(|l| 0.5 * (l.limits.q_min + l.limits.q_max))
        .collect();
    let mut probes = vec![mid.clone(), vec![0.0; n]];
    for k in 0..n {
        let mut q = mid.clone();
        q[k] = model.links[k].limits.q_min;
        probes.push(q);
    }
    for q in probes {
        let h = crate::robot::inertia_matrix(model, &mut data, &q);
        if nalgebra::Cholesky::new(h).is_none() {
            return Err(RobotFileError::Invalid {
                origin: origin.to_string(),
                field: "link".to_string(),
                message: format!(
                    "the joint-space inertia matrix is not positive definite at q = {q:?}: \
                     every joint needs mass, inertia or motor inertia that it moves"
                ),
            });
        }
    }
    Ok(())
}
