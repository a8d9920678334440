//! The drive contract at the service's edge (`docs/contract.md` §4a, issue
//! #26): a robot whose drive is not synchronised to the major cycle makes
//! `state.sample_phase` required — refused when absent over REST and gRPC,
//! verified at 0 exactly as a synchronised drive, refused (not modelled) at
//! any other phase — and says so in `GET /v1/robot` and the OpenAPI
//! document; a robot file whose drive the proof does not cover (a delay) is
//! refused before the service binds.

mod common;

use std::sync::Arc;

use common::scenario::{curtain_x, master, request_along};
use common::service::{TestServer, config, rest_verify, start, start_with_model};
use reachguard::robot::RobotModel;
use reachguard::service::Server;
use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;
use reachguard::verify::{VerifyRequest, VerifyResponse};
use serde_json::Value;

fn request() -> VerifyRequest {
    let m = master(&[0.0; 6], &[0.5; 6], 2.0);
    request_along(&m, 0.5, 0.1, vec![curtain_x(2.0)], false)
}

async fn verify(s: &TestServer, req: &VerifyRequest) -> (u16, Value) {
    rest_verify(s, serde_json::to_string(req).unwrap()).await
}

async fn get(s: &TestServer, path: &str) -> Value {
    reqwest::get(s.url(path))
        .await
        .unwrap()
        .json()
        .await
        .unwrap()
}

/// The PUMA with its drive's clock free-running (the same dynamics and
/// table: only the drive's description differs).
fn unsynchronised() -> Arc<RobotModel> {
    let (model, _) = common::puma_table();
    let mut m = (*model).clone();
    m.controller.synchronised = false;
    Arc::new(m)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_drive_off_the_major_cycle_must_state_its_phase() {
    let s = start_with_model(config(&[]), unsynchronised()).await;
    let robot = get(&s, "/v1/robot").await;
    assert_eq!(robot["controller"]["synchronised"], false, "{robot}");
    let doc = get(&s, "/v1/openapi.json").await;
    let required = doc["components"]["schemas"]["MeasuredState"]["required"]
        .as_array()
        .unwrap();
    assert!(required.contains(&"sample_phase".into()), "{required:?}");

    // absent: refused, naming the field, over both encodings
    let req = request();
    assert_eq!(req.state.sample_phase, None);
    let (status, body) = verify(&s, &req).await;
    assert_eq!(status, 400, "{body}");
    assert_eq!(body["field"], "state.sample_phase", "{body}");
    assert!(
        body["error"].as_str().unwrap().contains("not synchronised"),
        "{body}"
    );
    let mut client = VerifierClient::connect(s.grpc_url()).await.unwrap();
    let err = client
        .verify(pb::VerifyRequest::from(&req))
        .await
        .unwrap_err();
    assert_eq!(err.code(), tonic::Code::InvalidArgument, "{err:?}");
    assert_eq!(
        err.metadata().get("reachguard-field").unwrap(),
        "state.sample_phase"
    );

    // a phase of 0: verified, as the synchronised drive's request
    let mut at_zero = req.clone();
    at_zero.state.sample_phase = Some(0.0);
    let (status, body) = verify(&s, &at_zero).await;
    assert_eq!(status, 200, "{body}");
    let unsync: VerifyResponse = serde_json::from_value(body).unwrap();
    let grpc = client
        .verify(pb::VerifyRequest::from(&at_zero))
        .await
        .unwrap()
        .into_inner();
    assert_eq!(grpc.verdicts.len(), unsync.verdicts.len());

    // any other phase: not modelled, so refused (never verified as 0)
    for phase in [1e-6, 0.002, 0.004 - 1e-9] {
        let mut off = req.clone();
        off.state.sample_phase = Some(phase);
        let (status, body) = verify(&s, &off).await;
        assert_eq!(status, 400, "{phase}: {body}");
        assert_eq!(body["field"], "state.sample_phase");
        assert!(
            body["error"].as_str().unwrap().contains("not modelled"),
            "{body}"
        );
    }
    drop(s);

    // the synchronised PUMA answers the same request (phase absent) alike
    let sync = start(config(&[])).await;
    let (status, body) = verify(&sync, &req).await;
    assert_eq!(status, 200, "{body}");
    let mut same: VerifyResponse = serde_json::from_value(body).unwrap();
    let mut unsync = unsync;
    same.compute_us = 0;
    unsync.compute_us = 0;
    assert_eq!(same, unsync);
    let robot = get(&sync, "/v1/robot").await;
    let c = &robot["controller"];
    assert_eq!(c["synchronised"], true);
    assert_eq!(c["delay"], 0);
    assert_eq!(c["filter"], "none");
    assert!(
        c["measurement"]["velocity"]["declared"]["source"].is_string(),
        "{c}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_drive_the_proof_does_not_cover_is_refused_before_binding() {
    let path = std::env::temp_dir().join(format!("reachguard-delayed-{}.toml", std::process::id()));
    std::fs::write(
        &path,
        reachguard::robot::PUMA560_TOML.replace("delay = 0", "delay = 1"),
    )
    .unwrap();
    let cfg = config(&[&format!("robot.file={}", path.display())]);
    let err = Server::new(cfg).check().unwrap_err().to_string();
    let _ = std::fs::remove_file(&path);
    assert!(err.contains("controller.delay"), "{err}");
    assert!(err.contains("not modelled"), "{err}");
}
