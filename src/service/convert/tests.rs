//! Unit tests of the conversions: requests and responses round-trip through
//! the messages and their binary encoding, and a message that does not
//! convert is refused naming the field the JSON parser names.

use std::sync::Arc;

use prost::Message;

use super::verdict::reason;
use crate::robot::RobotModel;
use crate::robot::StateUncertainty;
use crate::service::proto::v1 as pb;
use crate::service::robot_info::{RobotInfo, TableSource, TableSummary};
use crate::verify::{
    Human, Options, Reason, ValidationError, Verdict, Verifier, VerifierConfig, VerifyError,
    VerifyRequest, VerifyResponse, parse_request,
};

const EXAMPLE: &str = include_str!("../../../config/requests/example.json");

fn example() -> VerifyRequest {
    parse_request(EXAMPLE.as_bytes()).expect("the example parses")
}

/// Through the message and its binary encoding and back.
fn through_proto(r: &VerifyRequest) -> Result<VerifyRequest, ValidationError> {
    let bytes = pb::VerifyRequest::from(r).encode_to_vec();
    VerifyRequest::try_from(pb::VerifyRequest::decode(bytes.as_slice()).unwrap())
}

/// The field the REST parser names for the example edited by `edit`.
fn json_error_field(
    edit: impl FnOnce(&mut serde_json::Map<String, serde_json::Value>) -> Option<serde_json::Value>,
) -> String {
    let mut j: serde_json::Value = serde_json::from_str(EXAMPLE).unwrap();
    edit(j.as_object_mut().unwrap());
    parse_request(j.to_string().as_bytes()).unwrap_err().field
}

/// A verifier over a coarse cell table (quick to build), torques by
/// interval RNEA.
fn verifier() -> Verifier {
    let model = Arc::new(RobotModel::puma560());
    let spec = crate::cells::GridSpec::parse("9x9x3x3", &model).expect("a grid");
    let table = crate::cells::CellTable::build(&model, &spec, |_, _| {}).expect("the grid builds");
    Verifier::with_table(model, Arc::new(table), true, VerifierConfig::default())
        .expect("a valid verifier")
}

#[test]
fn example_request_round_trips() {
    let r = example();
    assert_eq!(through_proto(&r).unwrap(), r);
}

#[test]
fn optional_parts_round_trip() {
    let mut r = example();
    r.state.integral = Some(vec![0.0, 1e-3, -2e-3, 0.0, 0.0, 5.0]);
    r.state_uncertainty = Some(StateUncertainty {
        q: vec![1e-4; 6],
        qd: vec![1e-3; 6],
    });
    r.human.v_max = None;
    r.options.include_sets = true;
    assert_eq!(through_proto(&r).unwrap(), r);
    // an empty integral is not an absent one
    r.state.integral = Some(vec![]);
    r.human = Human {
        light_curtains: vec![],
        v_max: None,
        response_time: None,
    };
    assert_eq!(through_proto(&r).unwrap(), r);
}

#[test]
fn nan_passes_through() {
    let mut r = example();
    r.state.q[2] = f64::NAN;
    let back = through_proto(&r).unwrap();
    assert!(back.state.q[2].is_nan());
    let err = verifier().verify(&back).unwrap_err();
    assert!(matches!(err, VerifyError::Invalid(_)), "{err:?}");
}

#[test]
fn absent_options_are_defaults_and_absent_human_is_refused() {
    let mut m = pb::VerifyRequest::from(&example());
    m.options = None;
    let r = VerifyRequest::try_from(m.clone()).unwrap();
    assert_eq!(r.options, Options::default());
    m.human = None;
    let e = VerifyRequest::try_from(m).unwrap_err();
    assert_eq!(e.field, "human");
    assert!(e.message.contains("missing field `human`"), "{e}");
}

#[test]
fn missing_state_is_named() {
    let mut m = pb::VerifyRequest::from(&example());
    m.state = None;
    let e = VerifyRequest::try_from(m).unwrap_err();
    assert_eq!(e.field, "state");
    assert_eq!(e.message, "missing field `state`");
    assert_eq!(e.field, json_error_field(|j| j.remove("state")));
}

#[test]
fn missing_committed_is_named() {
    let mut m = pb::VerifyRequest::from(&example());
    m.committed = None;
    let e = VerifyRequest::try_from(m).unwrap_err();
    assert_eq!(e.field, "committed");
    assert_eq!(e.message, "missing field `committed`");
    assert_eq!(e.field, json_error_field(|j| j.remove("committed")));
}

#[test]
fn bad_normal_length_is_named() {
    let mut m = pb::VerifyRequest::from(&example());
    let h = m.human.as_mut().unwrap();
    h.light_curtains.push(h.light_curtains[0].clone());
    h.light_curtains[1].normal = vec![1.0, 0.0];
    let e = VerifyRequest::try_from(m).unwrap_err();
    assert_eq!(e.field, "human.light_curtains[1].normal");
    assert!(e.message.contains("length 2"), "{}", e.message);
    let rest = json_error_field(|j| {
        let curtains = j["human"]["light_curtains"].as_array_mut().unwrap();
        curtains.push(curtains[0].clone());
        curtains[1]["normal"] = serde_json::json!([1.0, 0.0]);
        None
    });
    assert_eq!(e.field, rest);
}

#[test]
fn candidate_without_trajectory_passes_to_validation() {
    let mut m = pb::VerifyRequest::from(&example());
    m.candidates[0].trajectory = None;
    m.candidates[0].stop = false;
    let r = VerifyRequest::try_from(m).unwrap();
    assert_eq!(r.candidates[0].trajectory, None);
    assert!(!r.candidates[0].stop);
    match verifier().verify(&r) {
        Err(VerifyError::Invalid(e)) => assert!(e.field.starts_with("candidates[0]"), "{e}"),
        other => panic!("expected a validation error, got {other:?}"),
    }
}

#[test]
fn verifier_response_round_trips() {
    let v = verifier();
    for include_sets in [false, true] {
        let mut r = example();
        r.options.include_sets = include_sets;
        let resp = v.verify(&r).expect("the example verifies");
        assert_eq!(resp.verdicts.len(), 2);
        assert_eq!(resp.verdicts.iter().all(|v| v.sets.is_some()), include_sets);
        let bytes = pb::VerifyResponse::from(&resp).encode_to_vec();
        let m = pb::VerifyResponse::decode(bytes.as_slice()).unwrap();
        assert_eq!(m.selected.map(|s| s as usize), resp.selected);
        assert_eq!(VerifyResponse::try_from(m).unwrap(), resp);
    }
}

#[test]
fn bad_reason_is_rejected() {
    let mut m = pb::VerifyResponse {
        selected: None,
        verdicts: vec![pb::Verdict::from(&Verdict {
            name: "x".into(),
            safe: false,
            reason: Reason::NoStop,
            violation_time: Some(4.0),
            braking_time: None,
            stationary_time: None,
            clearance: None,
            torque_bounds: None,
            stop: None,
            sets: None,
        })],
        compute_us: 1,
    };
    assert_eq!(m.verdicts[0].reason, pb::Reason::NoStop as i32);
    m.verdicts[0].reason = pb::Reason::Unspecified as i32;
    let e = VerifyResponse::try_from(m.clone()).unwrap_err();
    assert_eq!(e.field, "verdicts[0].reason", "{e}");
    m.verdicts[0].reason = 42;
    assert!(VerifyResponse::try_from(m).is_err());
}

#[test]
fn reasons_map_both_ways() {
    for r in [
        Reason::Ok,
        Reason::Collision,
        Reason::JointLimit,
        Reason::VelocityLimit,
        Reason::TorqueLimit,
        Reason::NoStop,
        Reason::SamplingLimit,
    ] {
        let p = pb::Reason::from(r);
        assert_eq!(reason(p as i32), Ok(r));
        // the proto name is REASON_ + the JSON name in upper case
        let json = serde_json::to_value(r).unwrap();
        let name = format!("REASON_{}", json.as_str().unwrap().to_uppercase());
        assert_eq!(p.as_str_name(), name);
    }
    assert_eq!(reason(0).unwrap_err().field, "reason");
    assert!(reason(42).is_err());
}

#[test]
fn robot_info_round_trips() {
    let model = RobotModel::puma560();
    let table = TableSummary {
        grid: "paper".into(),
        cells: 1234,
        memory_bytes: 56789,
        engine: "table".into(),
        source: TableSource::Built,
        build_seconds: Some(1.5),
        path: None,
    };
    let info = RobotInfo::new(&model, &VerifierConfig::default(), &[0.5; 6], Some(table));
    let bytes = pb::RobotInfo::from(&info).encode_to_vec();
    let m = pb::RobotInfo::decode(bytes.as_slice()).unwrap();
    assert_eq!(m.dof, 6);
    assert_eq!(RobotInfo::try_from(m).unwrap(), info);
}
