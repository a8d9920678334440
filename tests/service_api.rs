//! The real service on `127.0.0.1:0` through a real tonic client and a real
//! reqwest client (issue #4): the engine's scenarios give identical verdicts
//! over REST, gRPC and the stream (and in-process); bad inputs are refused
//! with the field named while the server keeps serving; load is shed with
//! 503 / RESOURCE_EXHAUSTED; deadlines give 504 / DEADLINE_EXCEEDED; the
//! other routes answer as the wire contract says; metrics move.

mod common;

use common::scenario::{curtain_x, master, request_along};
use common::service::{TestServer, config, rest_verify, start};
use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;
use reachguard::verify::{VerifyRequest, VerifyResponse};
use serde_json::{Value, json};

/// The scenarios of `tests/verify_scenarios.rs`: far (safe), close and fast
/// (collision, stop safe), joint limit.
fn scenarios() -> Vec<(&'static str, VerifyRequest)> {
    let far = master(
        &[2.6, 0.2, -0.8, 0.0, 0.3, 0.0],
        &[2.9, 0.3, -0.9, 0.2, 0.4, 0.1],
        2.0,
    );
    let close = master(
        &[-1.4, 0.0, -1.4, 0.0, 0.0, 0.0],
        &[-0.2, 0.0, -1.4, 0.0, 0.0, 0.0],
        2.4,
    );
    let limit = master(
        &[0.0, 0.3, -1.0, 0.0, 1.5, 0.0],
        &[0.0, 0.3, -1.0, 0.0, 1.9, 0.0],
        0.8,
    );
    vec![
        (
            "far",
            request_along(&far, 0.5, 0.1, vec![curtain_x(2.5)], false),
        ),
        (
            "close",
            request_along(&close, 1.1, 0.1, vec![curtain_x(1.2)], false),
        ),
        (
            "joint_limit",
            request_along(&limit, 0.35, 0.1, vec![], false),
        ),
        (
            "far_sets",
            request_along(&far, 0.5, 0.1, vec![curtain_x(2.5)], true),
        ),
    ]
}

fn without_time(mut r: VerifyResponse) -> VerifyResponse {
    r.compute_us = 0;
    r
}

/// A gRPC client; responses with sets can be several MB.
async fn grpc(s: &TestServer) -> VerifierClient<tonic::transport::Channel> {
    VerifierClient::connect(s.grpc_url())
        .await
        .unwrap()
        .max_decoding_message_size(64 << 20)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn scenarios_give_identical_verdicts_over_rest_grpc_and_the_stream() {
    let s = start(config(&[])).await;
    let verifier = common::puma_verifier(Default::default());
    let mut client = grpc(&s).await;
    let reqs = scenarios();
    let mut expected = Vec::new();
    for (name, req) in &reqs {
        let local = without_time(verifier.verify(req).unwrap());
        let (status, body) = rest_verify(&s, serde_json::to_string(req).unwrap()).await;
        assert_eq!(status, 200, "{name}: {body}");
        let rest: VerifyResponse = serde_json::from_value(body).unwrap();
        assert_eq!(
            without_time(rest),
            local,
            "{name}: REST differs from in-process"
        );
        let g = client
            .verify(pb::VerifyRequest::from(req))
            .await
            .unwrap()
            .into_inner();
        let g = without_time(VerifyResponse::try_from(g).unwrap());
        assert_eq!(g, local, "{name}: gRPC differs from in-process");
        expected.push(local);
    }
    // the known answers
    assert_eq!(expected[0].selected, Some(0));
    assert!(!expected[1].verdicts[0].safe && expected[1].verdicts[1].safe);
    assert_eq!(
        expected[1].verdicts[0].reason,
        reachguard::verify::Reason::Collision
    );
    assert_eq!(
        expected[2].verdicts[0].reason,
        reachguard::verify::Reason::JointLimit
    );
    assert!(
        expected[3].verdicts[0]
            .sets
            .as_ref()
            .is_some_and(|s| !s.is_empty())
    );

    // the stream: all requests on one stream, twice, one reply each, in order
    let outbound: Vec<pb::VerifyRequest> = reqs
        .iter()
        .chain(reqs.iter())
        .map(|(_, r)| pb::VerifyRequest::from(r))
        .collect();
    let mut replies = client
        .verify_stream(tokio_stream::iter(outbound))
        .await
        .unwrap()
        .into_inner();
    let mut i = 0;
    while let Some(reply) = replies.message().await.unwrap() {
        let Some(pb::stream_reply::Outcome::Response(r)) = reply.outcome else {
            panic!("reply {i}: {reply:?}");
        };
        let r = without_time(VerifyResponse::try_from(r).unwrap());
        assert_eq!(r, expected[i % reqs.len()], "stream reply {i}");
        i += 1;
    }
    assert_eq!(i, 2 * reqs.len(), "one reply per request");
    s.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stop_beyond_the_motor_torques_is_torque_limit_over_the_service() {
    let s = start(config(&[
        "verifier.braking.t_min=0.02",
        "verifier.braking.t_max=0.02",
    ]))
    .await;
    let m = master(
        &[0.0, -0.3, -1.0, 0.0, 0.0, 0.0],
        &[0.0, 1.2, -1.0, 0.0, 0.0, 0.0],
        2.0,
    );
    let req = request_along(&m, 0.8, 0.1, vec![], false);
    let (status, body) = rest_verify(&s, serde_json::to_string(&req).unwrap()).await;
    assert_eq!(status, 200, "{body}");
    assert_eq!(body["selected"], Value::Null);
    for v in body["verdicts"].as_array().unwrap() {
        assert_eq!(v["reason"], "torque_limit", "{v}");
    }
    let g = grpc(&s)
        .await
        .verify(pb::VerifyRequest::from(&req))
        .await
        .unwrap();
    for v in &g.get_ref().verdicts {
        assert_eq!(v.reason(), pb::Reason::TorqueLimit);
    }
}

/// A valid base request and mutations that break one field each.
fn bad_requests() -> Vec<(&'static str, VerifyRequest, &'static str)> {
    let m = master(&[0.0; 6], &[0.5; 6], 2.0);
    let base = request_along(&m, 0.5, 0.1, vec![curtain_x(2.0)], false);
    let mut out: Vec<(&'static str, VerifyRequest, &'static str)> = Vec::new();
    let mut add = |what: &'static str, field: &'static str, f: &dyn Fn(&mut VerifyRequest)| {
        let mut r = base.clone();
        f(&mut r);
        out.push((what, r, field));
    };
    add("NaN position", "state.q[2]", &|r| r.state.q[2] = f64::NAN);
    add("infinite velocity", "state.qd[0]", &|r| {
        r.state.qd[0] = f64::INFINITY
    });
    add("short q", "state.q", &|r| {
        r.state.q.pop();
    });
    add("long qd", "state.qd", &|r| r.state.qd.push(0.0));
    add("integral under PD", "state.integral", &|r| {
        r.state.integral = Some(vec![0.1; 6])
    });
    // the PUMA's drive samples at t_k: a phase is 0 or absent, in [0, T_s)
    add(
        "phase of a synchronised drive",
        "state.sample_phase",
        &|r| r.state.sample_phase = Some(0.001),
    );
    add("negative phase", "state.sample_phase", &|r| {
        r.state.sample_phase = Some(-0.001)
    });
    add("phase of a whole sample", "state.sample_phase", &|r| {
        r.state.sample_phase = Some(0.004)
    });
    add("negative uncertainty", "state_uncertainty.q[1]", &|r| {
        r.state_uncertainty = Some(reachguard::verify::StateUncertainty {
            q: vec![0.0, -1e-3, 0.0, 0.0, 0.0, 0.0],
            qd: vec![0.0; 6],
        })
    });
    add("short uncertainty", "state_uncertainty.qd", &|r| {
        r.state_uncertainty = Some(reachguard::verify::StateUncertainty {
            q: vec![0.0; 6],
            qd: vec![0.0; 5],
        })
    });
    add("negative duration", "committed.pieces[0].duration", &|r| {
        r.committed.pieces[0].duration = -0.1
    });
    add("zero duration", "committed.pieces[0].duration", &|r| {
        r.committed.pieces[0].duration = 0.0
    });
    add("no pieces", "committed.pieces", &|r| {
        r.committed.pieces.clear()
    });
    add("missing joint row", "committed.pieces[0].coeffs", &|r| {
        r.committed.pieces[0].coeffs.pop();
    });
    add("degree 8", "committed.pieces[0].coeffs[0]", &|r| {
        r.committed.pieces[0].coeffs[0] = vec![0.0; 9]
    });
    add(
        "NaN coefficient",
        "committed.pieces[0].coeffs[4][1]",
        &|r| r.committed.pieces[0].coeffs[4][1] = f64::NAN,
    );
    add(
        "discontinuous join",
        "candidates[0].trajectory.pieces[0].coeffs[3]",
        &|r| r.candidates[0].trajectory.as_mut().unwrap().pieces[0].coeffs[3][0] += 0.01,
    );
    add("empty candidates", "candidates", &|r| r.candidates.clear());
    add("too many candidates", "candidates", &|r| {
        let c = r.candidates[1].clone();
        r.candidates = vec![c; 17];
    });
    add("empty name", "candidates[0].name", &|r| {
        r.candidates[0].name = " ".into()
    });
    add("trajectory and stop", "candidates[0]", &|r| {
        r.candidates[0].stop = true
    });
    add("neither trajectory nor stop", "candidates[1]", &|r| {
        r.candidates[1].stop = false
    });
    add("non-unit normal", "human.light_curtains[0].normal", &|r| {
        r.human.light_curtains[0].normal = [0.0, 0.0, 2.0]
    });
    add("negative v_max", "human.v_max", &|r| {
        r.human.v_max = Some(-1.0)
    });
    add("negative response time", "human.response_time", &|r| {
        r.human.response_time = Some(-0.05)
    });
    add(
        "negative since_interrupted",
        "human.light_curtains[0].since_interrupted",
        &|r| r.human.light_curtains[0].since_interrupted = Some(-1.0),
    );
    // the floors: a request may only be more conservative than the service
    add("v_max below the floor", "human.v_max", &|r| {
        r.human.v_max = Some(1.0)
    });
    add(
        "response time below the floor",
        "human.response_time",
        &|r| r.human.response_time = Some(0.0),
    );
    add(
        "uncertainty below the floor",
        "state_uncertainty.q[0]",
        &|r| {
            r.state_uncertainty = Some(reachguard::verify::StateUncertainty {
                q: vec![0.0; 6],
                qd: vec![1e-4; 6],
            })
        },
    );
    add(
        "committed beyond the horizon",
        "committed.pieces[0].duration",
        &|r| r.committed.pieces[0].duration = 5.0,
    );
    add("too many pieces", "committed.pieces", &|r| {
        let p = r.committed.pieces[0].clone();
        r.committed.pieces = vec![p; 9];
    });
    out
}

/// JSON serialises NaN/∞ as `null`: the REST error then names the same field
/// (as a type error); keep the comparison to the field path.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_inputs_are_refused_with_the_field_named_and_the_server_keeps_serving() {
    let s = start(config(&[
        "server.max_request_bytes=65536",
        "verifier.max_pieces=8",
    ]))
    .await;
    let mut client = grpc(&s).await;
    let cases = bad_requests();
    assert!(cases.len() >= 20, "{} cases", cases.len());
    let mut fields = std::collections::BTreeSet::new();
    for (what, req, field) in &cases {
        let (status, body) = rest_verify(&s, serde_json::to_string(req).unwrap()).await;
        assert_eq!(status, 400, "{what}: REST {body}");
        assert_eq!(body["field"], *field, "{what}: REST {body}");
        assert!(!body["error"].as_str().unwrap().is_empty(), "{what}");
        assert_eq!(body["code"], "INVALID_ARGUMENT", "{what}");
        let err = client
            .verify(pb::VerifyRequest::from(req))
            .await
            .unwrap_err();
        assert_eq!(err.code(), tonic::Code::InvalidArgument, "{what}: {err:?}");
        let f = err
            .metadata()
            .get("reachguard-field")
            .map(|v| v.to_str().unwrap().to_string());
        assert_eq!(f.as_deref(), Some(*field), "{what}: gRPC {err:?}");
        // the same field as a google.rpc.BadRequest violation in the details
        let bad = tonic_types::StatusExt::get_details_bad_request(&err)
            .unwrap_or_else(|| panic!("{what}: no BadRequest details in {err:?}"));
        assert_eq!(bad.field_violations.len(), 1, "{what}: {bad:?}");
        assert_eq!(bad.field_violations[0].field, *field, "{what}");
        assert!(
            !bad.field_violations[0].description.is_empty()
                && err
                    .message()
                    .ends_with(&bad.field_violations[0].description),
            "{what}: {bad:?} vs {}",
            err.message()
        );
        assert!(
            err.message().starts_with(field),
            "{what}: {}",
            err.message()
        );
        fields.insert(*what);
    }
    assert_eq!(fields.len(), cases.len(), "distinct cases");

    // JSON-level faults (REST only)
    let mut good_req = cases[0].1.clone();
    good_req.state.q[2] = 0.0; // cases[0] is the NaN position
    let good = serde_json::to_value(&good_req).unwrap();
    let mut raw: Vec<(&str, String, &str)> = Vec::new();
    let mut v = good.clone();
    v["state"]["q"] = json!("fast");
    raw.push(("wrong type", v.to_string(), "state.q"));
    let mut v = good.clone();
    v.as_object_mut().unwrap().remove("state");
    raw.push(("missing state", v.to_string(), "state"));
    let mut v = good.clone();
    v["options"] = json!({"include_set": true});
    raw.push(("unknown option", v.to_string(), "options.include_set"));
    // fail-safe: the human is required, and an empty cell says so explicitly
    let mut v = good.clone();
    v.as_object_mut().unwrap().remove("human");
    raw.push(("missing human", v.to_string(), "human"));
    let mut v = good.clone();
    v["human"].as_object_mut().unwrap().remove("light_curtains");
    raw.push(("missing curtains", v.to_string(), "human.light_curtains"));
    let mut v = good.clone();
    v["human"]["light_curtains"][0]["since_clear"] = json!(0.0);
    raw.push((
        "the old curtain field",
        v.to_string(),
        "human.light_curtains[0].since_clear",
    ));
    raw.push(("not JSON", "{\"state\": [1,".to_string(), "state"));
    raw.push(("oversized body", " ".repeat(70_000), "body"));
    for (what, body, field_prefix) in raw {
        let (status, resp) = rest_verify(&s, body).await;
        assert_eq!(status, 400, "{what}: {resp}");
        let f = resp["field"].as_str().unwrap();
        assert!(f.starts_with(field_prefix), "{what}: field {f:?} in {resp}");
        assert!(!resp["error"].as_str().unwrap().is_empty());
    }
    // the oversized body says so (not "cannot read"), with the limit
    let (_, resp) = rest_verify(&s, " ".repeat(70_000)).await;
    assert_eq!(
        resp["error"], "request body larger than 65536 bytes",
        "{resp}"
    );
    // a missing field names it in the message
    let mut v = good.clone();
    v.as_object_mut().unwrap().remove("state");
    let (_, resp) = rest_verify(&s, v.to_string()).await;
    assert!(resp["error"].as_str().unwrap().contains("state"), "{resp}");
    // over gRPC, a request without a Human message is refused the same way
    let mut m = pb::VerifyRequest::from(&cases[0].1);
    m.state.as_mut().unwrap().q[2] = 0.0;
    m.human = None;
    let err = client.verify(m).await.unwrap_err();
    assert_eq!(err.code(), tonic::Code::InvalidArgument, "{err:?}");
    assert_eq!(
        err.metadata()
            .get("reachguard-field")
            .unwrap()
            .to_str()
            .unwrap(),
        "human"
    );
    // an oversized gRPC message
    let mut big = cases[0].1.clone();
    big.state.q[2] = 0.0;
    big.candidates[0].name = "x".repeat(70_000);
    let err = client
        .verify(pb::VerifyRequest::from(&big))
        .await
        .unwrap_err();
    assert!(
        matches!(
            err.code(),
            tonic::Code::InvalidArgument | tonic::Code::OutOfRange | tonic::Code::ResourceExhausted
        ),
        "{err:?}"
    );

    // still serving, both ways
    let ok = &scenarios()[0].1;
    let (status, _) = rest_verify(&s, serde_json::to_string(ok).unwrap()).await;
    assert_eq!(status, 200);
    client.verify(pb::VerifyRequest::from(ok)).await.unwrap();

    // a bad request on the stream gets an error reply and the stream goes on
    let msgs = vec![
        pb::VerifyRequest::from(&cases[0].1),
        pb::VerifyRequest::from(ok),
    ];
    let mut replies = client
        .verify_stream(tokio_stream::iter(msgs))
        .await
        .unwrap()
        .into_inner();
    let first = replies.message().await.unwrap().unwrap();
    match first.outcome {
        Some(pb::stream_reply::Outcome::Error(e)) => {
            assert_eq!(e.code, "INVALID_ARGUMENT");
            assert_eq!(e.field, cases[0].2);
        }
        other => panic!("expected an error reply, got {other:?}"),
    }
    let second = replies.message().await.unwrap().unwrap();
    assert!(matches!(
        second.outcome,
        Some(pb::stream_reply::Outcome::Response(_))
    ));
}

/// A request heavy enough to take milliseconds: sets on, many candidates.
fn heavy_request() -> VerifyRequest {
    let far = master(
        &[2.6, 0.2, -0.8, 0.0, 0.3, 0.0],
        &[2.9, 0.3, -0.9, 0.2, 0.4, 0.1],
        2.0,
    );
    let mut r = request_along(&far, 0.5, 0.1, vec![curtain_x(2.5)], true);
    let c = r.candidates[0].clone();
    r.candidates = vec![c; 12];
    r
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn beyond_the_concurrency_limit_requests_get_503_and_resource_exhausted() {
    let s = start(config(&[
        "server.concurrency_limit=1",
        "server.deadline_ms=10000",
    ]))
    .await;
    let body = serde_json::to_string(&heavy_request()).unwrap();
    let http = reqwest::Client::new();
    let calls = (0..16).map(|_| {
        let (http, url, body) = (http.clone(), s.url("/v1/verify"), body.clone());
        async move {
            let r = http.post(url).body(body).send().await.unwrap();
            let status = r.status().as_u16();
            let retry = r.headers().get("retry-after").is_some();
            (status, retry, r.json::<Value>().await.unwrap())
        }
    });
    let results = futures_join(calls.collect()).await;
    let shed: Vec<_> = results.iter().filter(|r| r.0 == 503).collect();
    let served = results.iter().filter(|r| r.0 == 200).count();
    assert!(
        !shed.is_empty(),
        "no request was shed: {:?}",
        results.iter().map(|r| r.0).collect::<Vec<_>>()
    );
    assert!(served >= 1, "nothing was served");
    assert_eq!(shed.len() + served, results.len(), "only 200 or 503");
    for (_, retry, body) in &shed {
        assert_eq!(body["code"], "RESOURCE_EXHAUSTED", "{body}");
        assert!(retry, "503 carries Retry-After");
    }
    // over gRPC
    let client = grpc(&s).await;
    let calls = (0..16).map(|_| {
        let mut c = client.clone();
        let req = pb::VerifyRequest::from(&heavy_request());
        async move { c.verify(req).await.map(|_| ()).map_err(|e| e.code()) }
    });
    let results = futures_join(calls.collect()).await;
    assert!(
        results.contains(&Err(tonic::Code::ResourceExhausted)),
        "{results:?}"
    );
    assert!(
        results
            .iter()
            .all(|r| r.is_ok() || *r == Err(tonic::Code::ResourceExhausted))
    );
}

/// Runs the futures concurrently on the runtime.
async fn futures_join<F>(futs: Vec<F>) -> Vec<F::Output>
where
    F: std::future::Future + Send + 'static,
    F::Output: Send + 'static,
{
    let hs: Vec<_> = futs.into_iter().map(tokio::spawn).collect();
    let mut out = Vec::new();
    for h in hs {
        out.push(h.await.unwrap());
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_missed_deadline_is_504_and_deadline_exceeded_never_a_verdict() {
    let s = start(config(&["server.deadline_ms=1"])).await;
    let req = heavy_request();
    let (status, body) = rest_verify(&s, serde_json::to_string(&req).unwrap()).await;
    assert_eq!(status, 504, "{body}");
    assert_eq!(body["code"], "DEADLINE_EXCEEDED");
    assert!(body.get("verdicts").is_none());
    let mut client = grpc(&s).await;
    let err = client
        .verify(pb::VerifyRequest::from(&req))
        .await
        .unwrap_err();
    assert_eq!(err.code(), tonic::Code::DeadlineExceeded, "{err:?}");
    drop(s);

    // the client's grpc-timeout shortens a generous configured deadline.
    // Sent as a raw HTTP/2 gRPC call: tonic's client enforces the same
    // header itself and may give up ("Timeout expired") before the server's
    // answer arrives, which would test the client, not the service. The
    // server's error comes trailers-only: `grpc-status` in the headers.
    let s = start(config(&["server.deadline_ms=60000"])).await;
    let message = prost::Message::encode_to_vec(&pb::VerifyRequest::from(&req));
    let mut frame = vec![0u8];
    frame.extend_from_slice(&(message.len() as u32).to_be_bytes());
    frame.extend_from_slice(&message);
    let h2 = reqwest::Client::builder()
        .http2_prior_knowledge()
        .build()
        .unwrap();
    let r = h2
        .post(s.url("/reachguard.v1.Verifier/Verify"))
        .header("content-type", "application/grpc")
        .header("te", "trailers")
        .header("grpc-timeout", "3m")
        .body(frame)
        .send()
        .await
        .unwrap();
    let status = r
        .headers()
        .get("grpc-status")
        .map(|v| v.to_str().unwrap().to_string());
    assert_eq!(
        status.as_deref(),
        Some("4"),
        "DEADLINE_EXCEEDED (4) from the service; headers {:?}",
        r.headers()
    );
    // and without it the same request is verified
    let mut client = grpc(&s).await;
    client.verify(pb::VerifyRequest::from(&req)).await.unwrap();
}

// -3.14 is the example configuration, not an approximation of π
#[allow(clippy::approx_constant)]
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_other_routes_answer_per_the_contract() {
    let s = start(config(&[])).await;
    let http = reqwest::Client::new();
    let get = |p: &str| http.get(s.url(p)).send();

    let r = get("/healthz").await.unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!(r.json::<Value>().await.unwrap()["status"], "ok");
    let r = get("/readyz").await.unwrap();
    assert_eq!(r.json::<Value>().await.unwrap()["status"], "ready");

    // robot: limits, gains, W, table
    let robot: Value = get("/v1/robot").await.unwrap().json().await.unwrap();
    assert_eq!(robot["dof"], 6);
    assert_eq!(robot["joints"].as_array().unwrap().len(), 6);
    assert_eq!(robot["table"]["cells"], 11025, "{robot}");
    assert!(robot["disturbance"][0].as_f64().unwrap() > 0.0);
    let g = grpc(&s)
        .await
        .get_robot(pb::GetRobotRequest {})
        .await
        .unwrap()
        .into_inner();
    assert_eq!(g.dof, 6);
    assert_eq!(g.name, robot["name"].as_str().unwrap());

    // dynamics: the same object as `reachguard dynamics`
    let q = [0.0, 0.78, -3.14, 0.0, 0.78, 0.0];
    let d: Value = http
        .post(s.url("/v1/dynamics"))
        .json(&json!({"q": q}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let model = reachguard::robot::RobotModel::puma560();
    let local =
        reachguard::robot::DynamicsReport::compute(&model, &q, &[0.0; 6], &[0.0; 6]).unwrap();
    assert_eq!(d, serde_json::to_value(&local).unwrap());
    let r = http
        .post(s.url("/v1/dynamics"))
        .json(&json!({"q": [0.0, 1.0]}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 400);
    assert_eq!(r.json::<Value>().await.unwrap()["field"], "q");

    // cells: the entry holding q, whose H encloses the point H
    let c: Value = get("/v1/cells?q=0,0.78,-2.0,0,0.78,0")
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let lo = &c["inertia"]["lo"];
    let hi = &c["inertia"]["hi"];
    let hq = reachguard::robot::DynamicsReport::compute(
        &model,
        &[0.0, 0.78, -2.0, 0.0, 0.78, 0.0],
        &[0.0; 6],
        &[0.0; 6],
    )
    .unwrap();
    for i in 0..6 {
        for j in 0..6 {
            let (l, h) = (lo[i][j].as_f64().unwrap(), hi[i][j].as_f64().unwrap());
            // the point value carries f64 rounding (structural zeros come
            // out as ~1e-18); the cell encloses the exact value
            let x = hq.inertia[i][j];
            assert!(
                l - 1e-12 <= x && x <= h + 1e-12,
                "H[{i}][{j}] = {x} ∉ [{l}, {h}]"
            );
        }
    }
    let r = get("/v1/cells?q=0,9,0,0,0,0").await.unwrap();
    assert_eq!(r.status(), 400);
    assert_eq!(r.json::<Value>().await.unwrap()["field"], "q");
    let r = get("/v1/cells").await.unwrap();
    assert_eq!(r.status(), 400);

    // OpenAPI
    let o: Value = get("/v1/openapi.json").await.unwrap().json().await.unwrap();
    assert!(o["openapi"].as_str().unwrap().starts_with("3.1"));
    assert!(o["paths"]["/v1/verify"]["post"].is_object());

    // unknown paths: JSON 404, not a gRPC error
    let r = get("/v2/nothing").await.unwrap();
    assert_eq!(r.status(), 404);
    assert!(
        r.headers()["content-type"]
            .to_str()
            .unwrap()
            .contains("json")
    );
    let b: Value = r.json().await.unwrap();
    assert!(b["error"].as_str().unwrap().contains("/v2/nothing"));
    let r = http.delete(s.url("/v1/verify")).send().await.unwrap();
    assert_eq!(r.status(), 405);

    // request ids come back
    let r = http
        .get(s.url("/healthz"))
        .header("x-request-id", "abc-123")
        .send()
        .await
        .unwrap();
    assert_eq!(r.headers()["x-request-id"], "abc-123");
    let r = get("/healthz").await.unwrap();
    assert!(r.headers().get("x-request-id").is_some());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn debug_routes_can_be_disabled_and_rest_can_have_its_own_port() {
    let s = common::service::start_with(config(&["server.debug_routes=false"]), true, true).await;
    assert_ne!(s.addr, s.rest_addr);
    let http = reqwest::Client::new();
    let r = http
        .post(s.url("/v1/dynamics"))
        .json(&json!({"q": [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
    let r = http
        .get(s.url("/v1/cells?q=0,0,0,0,0,0"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);
    let (status, _) = rest_verify(&s, serde_json::to_string(&scenarios()[0].1).unwrap()).await;
    assert_eq!(status, 200);
    // gRPC on the other port
    grpc(&s)
        .await
        .get_robot(pb::GetRobotRequest {})
        .await
        .unwrap();
}

fn metric(text: &str, name: &str, label: &str) -> f64 {
    text.lines()
        .filter(|l| l.starts_with(name) && l.contains(label))
        .filter_map(|l| l.rsplit(' ').next()?.parse::<f64>().ok())
        .sum()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn metrics_move() {
    let s = start(config(&[])).await;
    let http = reqwest::Client::new();
    let scrape = || async {
        http.get(s.url("/metrics"))
            .send()
            .await
            .unwrap()
            .text()
            .await
            .unwrap()
    };
    // metrics are process-wide (other tests of this binary add to them):
    // compare before and after, by at least what this test did
    let before = scrape().await;
    let req = &scenarios()[1].1; // collision + ok
    for _ in 0..3 {
        let (st, _) = rest_verify(&s, serde_json::to_string(req).unwrap()).await;
        assert_eq!(st, 200);
    }
    let (st, _) = rest_verify(&s, "{}".into()).await;
    assert_eq!(st, 400);
    let after = scrape().await;
    let d = |name: &str, label: &str| metric(&after, name, label) - metric(&before, name, label);
    assert!(
        d("reachguard_verdicts_total", "reason=\"collision\"") >= 3.0,
        "{after}"
    );
    assert!(d("reachguard_verdicts_total", "reason=\"ok\"") >= 3.0);
    assert!(d("reachguard_rejections_total", "cause=\"invalid\"") >= 1.0);
    assert!(
        d(
            "reachguard_verify_duration_seconds_count",
            "transport=\"rest\""
        ) >= 3.0
    );
    assert!(d("reachguard_candidates_per_request_count", "") >= 3.0);
    assert!(after.contains("reachguard_requests_in_flight"));
    assert!(after.contains("reachguard_table_build_seconds"));
}
