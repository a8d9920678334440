//! The standard gRPC tooling services next to `reachguard.v1.Verifier`:
//! `grpc.health.v1.Health` (SERVING once ready, NOT_SERVING while the cell
//! table loads) and gRPC server reflection v1 (lists the services, serves the
//! file descriptor of a symbol). While the table builds, `/readyz` says
//! "loading" and verify requests get 503 / `UNAVAILABLE`.

mod common;

use std::time::{Duration, Instant};

use common::service::{TempTable, TestServer, config, start, start_unready, wait_ready};
use prost::Message;
use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;
use serde_json::Value;
use tonic::transport::Channel;
use tonic_health::pb::HealthCheckRequest;
use tonic_health::pb::health_check_response::ServingStatus;
use tonic_health::pb::health_client::HealthClient;
use tonic_reflection::pb::v1::server_reflection_client::ServerReflectionClient;
use tonic_reflection::pb::v1::server_reflection_request::MessageRequest;
use tonic_reflection::pb::v1::server_reflection_response::MessageResponse;
use tonic_reflection::pb::v1::{ServerReflectionRequest, ServerReflectionResponse};

const VERIFIER: &str = "reachguard.v1.Verifier";
const HEALTH: &str = "grpc.health.v1.Health";

async fn channel(s: &TestServer) -> Channel {
    Channel::from_shared(s.grpc_url())
        .unwrap()
        .connect()
        .await
        .unwrap()
}

/// The status `Check` reports for `service`.
async fn health_status(client: &mut HealthClient<Channel>, service: &str) -> ServingStatus {
    let r = client
        .check(HealthCheckRequest {
            service: service.to_string(),
        })
        .await
        .unwrap_or_else(|e| panic!("Check({service:?}): {e}"))
        .into_inner();
    ServingStatus::try_from(r.status).unwrap()
}

/// The names of the encoded file descriptors of a reflection reply.
fn file_names(files: &[Vec<u8>]) -> Vec<String> {
    files
        .iter()
        .map(|b| {
            FileDescriptorProto::decode(b.as_slice())
                .expect("a file descriptor")
                .name()
                .to_string()
        })
        .collect()
}

/// One reflection request on its own stream; the one response.
async fn reflect(
    client: &mut ServerReflectionClient<Channel>,
    request: MessageRequest,
) -> ServerReflectionResponse {
    let req = ServerReflectionRequest {
        host: String::new(),
        message_request: Some(request),
    };
    let mut replies = client
        .server_reflection_info(tokio_stream::iter(vec![req]))
        .await
        .unwrap()
        .into_inner();
    let first = replies
        .message()
        .await
        .unwrap()
        .expect("one reflection reply");
    assert!(
        replies.message().await.unwrap().is_none(),
        "one reply per request"
    );
    first
}

// The parts of `google.protobuf.FileDescriptorProto` this test reads (prost
// skips the other fields).
#[derive(Clone, PartialEq, prost::Message)]
struct FileDescriptorProto {
    #[prost(string, optional, tag = "1")]
    name: Option<String>,
    #[prost(string, optional, tag = "2")]
    package: Option<String>,
    #[prost(string, repeated, tag = "3")]
    dependency: Vec<String>,
    #[prost(message, repeated, tag = "6")]
    service: Vec<ServiceDescriptorProto>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct ServiceDescriptorProto {
    #[prost(string, optional, tag = "1")]
    name: Option<String>,
    #[prost(message, repeated, tag = "2")]
    method: Vec<MethodDescriptorProto>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct MethodDescriptorProto {
    #[prost(string, optional, tag = "1")]
    name: Option<String>,
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_says_serving_once_ready() {
    let s = start(config(&[])).await;
    let mut client = HealthClient::new(channel(&s).await);
    assert_eq!(health_status(&mut client, "").await, ServingStatus::Serving);
    assert_eq!(
        health_status(&mut client, VERIFIER).await,
        ServingStatus::Serving
    );
    let unknown = client
        .check(HealthCheckRequest {
            service: "no.such.Service".to_string(),
        })
        .await
        .unwrap_err();
    assert_eq!(unknown.code(), tonic::Code::NotFound, "{unknown}");

    // Watch starts with the current status
    let mut watch = client
        .watch(HealthCheckRequest {
            service: VERIFIER.to_string(),
        })
        .await
        .unwrap()
        .into_inner();
    let first = watch.message().await.unwrap().unwrap();
    assert_eq!(
        ServingStatus::try_from(first.status).unwrap(),
        ServingStatus::Serving
    );
    drop(watch);
    s.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn reflection_lists_the_services_and_serves_their_descriptors() {
    let s = start(config(&[])).await;
    let mut client = ServerReflectionClient::new(channel(&s).await);

    let r = reflect(&mut client, MessageRequest::ListServices(String::new())).await;
    let Some(MessageResponse::ListServicesResponse(list)) = r.message_response else {
        panic!("expected a service list, got {r:?}");
    };
    let names: Vec<&str> = list.service.iter().map(|s| s.name.as_str()).collect();
    // (each reflection version lists itself; v1alpha is tested below)
    for want in [VERIFIER, HEALTH, "grpc.reflection.v1.ServerReflection"] {
        assert!(names.contains(&want), "{want} in {names:?}");
    }

    // the file that declares the Verifier, with its methods
    let r = reflect(
        &mut client,
        MessageRequest::FileContainingSymbol(VERIFIER.to_string()),
    )
    .await;
    let Some(MessageResponse::FileDescriptorResponse(fd)) = r.message_response else {
        panic!("expected a file descriptor, got {r:?}");
    };
    let files: Vec<FileDescriptorProto> = fd
        .file_descriptor_proto
        .iter()
        .map(|b| FileDescriptorProto::decode(b.as_slice()).unwrap())
        .collect();
    let file = files
        .iter()
        .find(|f| f.service.iter().any(|s| s.name() == "Verifier"))
        .unwrap_or_else(|| panic!("no file declares Verifier: {files:?}"));
    assert_eq!(file.package(), "reachguard.v1");
    assert_eq!(file.name(), "reachguard/v1/verifier.proto");
    let verifier = file
        .service
        .iter()
        .find(|s| s.name() == "Verifier")
        .unwrap();
    let methods: Vec<&str> = verifier.method.iter().map(|m| m.name()).collect();
    assert_eq!(methods, ["Verify", "VerifyStream", "GetRobot"]);

    // a message type and a method resolve to the same file
    for symbol in [
        "reachguard.v1.VerifyRequest",
        "reachguard.v1.Verifier.Verify",
    ] {
        let r = reflect(
            &mut client,
            MessageRequest::FileContainingSymbol(symbol.to_string()),
        )
        .await;
        let Some(MessageResponse::FileDescriptorResponse(fd)) = r.message_response else {
            panic!("{symbol}: expected a file descriptor, got {r:?}");
        };
        let names = file_names(&fd.file_descriptor_proto);
        assert!(
            names.iter().any(|n| n == "reachguard/v1/verifier.proto"),
            "{symbol}: {names:?}"
        );
    }

    // the health service is described too
    let r = reflect(
        &mut client,
        MessageRequest::FileContainingSymbol(HEALTH.to_string()),
    )
    .await;
    let Some(MessageResponse::FileDescriptorResponse(fd)) = r.message_response else {
        panic!("expected the health file descriptor, got {r:?}");
    };
    let health = FileDescriptorProto::decode(fd.file_descriptor_proto[0].as_slice()).unwrap();
    assert_eq!(health.package(), "grpc.health.v1");

    // an unknown symbol ends that stream with NOT_FOUND (tonic-reflection
    // answers with a status, not an ErrorResponse), and the server goes on
    let mut replies = client
        .server_reflection_info(tokio_stream::iter(vec![ServerReflectionRequest {
            host: String::new(),
            message_request: Some(MessageRequest::FileContainingSymbol(
                "reachguard.v1.NoSuchThing".to_string(),
            )),
        }]))
        .await
        .unwrap()
        .into_inner();
    let e = replies.message().await.unwrap_err();
    assert_eq!(e.code(), tonic::Code::NotFound, "{e}");
    let r = reflect(&mut client, MessageRequest::ListServices(String::new())).await;
    assert!(matches!(
        r.message_response,
        Some(MessageResponse::ListServicesResponse(_))
    ));
    let mut health = HealthClient::new(channel(&s).await);
    assert_eq!(
        health_status(&mut health, VERIFIER).await,
        ServingStatus::Serving
    );
    s.stop().await.unwrap();
}

fn example_json() -> String {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("config/requests/example.json");
    std::fs::read_to_string(path).unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn while_the_table_builds_health_and_verify_say_not_ready() {
    // the `default` grid (32400 cells): about 2 s on two cores in this profile
    let table = TempTable::new();
    let cfg = config(&[
        &format!("table.path={}", table.0.display()),
        "table.grid=default",
    ]);
    let started = Instant::now();
    let s = start_unready(cfg).await;
    let http = reqwest::Client::new();
    let mut health = HealthClient::new(channel(&s).await);
    let mut verifier = VerifierClient::new(channel(&s).await).max_decoding_message_size(64 << 20);
    let request = reachguard::verify::parse_request(example_json().as_bytes()).unwrap();

    // liveness answers at once
    let live = http.get(s.url("/healthz")).send().await.unwrap();
    assert_eq!(live.status(), 200);

    let ready = http.get(s.url("/readyz")).send().await.unwrap();
    assert_eq!(ready.status(), 503);
    let ready: Value = ready.json().await.unwrap();
    assert_eq!(ready["status"], "loading", "{ready}");
    let detail = ready["detail"].as_str().unwrap_or_default();
    assert!(
        detail.contains("cell table"),
        "the detail says what is loading: {ready}"
    );

    assert_eq!(
        health_status(&mut health, VERIFIER).await,
        ServingStatus::NotServing
    );

    let r = http
        .post(s.url("/v1/verify"))
        .header("content-type", "application/json")
        .body(example_json())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 503);
    assert_eq!(
        r.headers().get("retry-after").map(|v| v.to_str().unwrap()),
        Some("1")
    );
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["code"], "UNAVAILABLE", "{body}");
    assert!(
        body["error"].as_str().unwrap().contains("not ready"),
        "{body}"
    );

    let e = verifier
        .verify(pb::VerifyRequest::from(&request))
        .await
        .unwrap_err();
    assert_eq!(e.code(), tonic::Code::Unavailable, "{e}");
    let e = verifier
        .get_robot(reachguard::service::proto::v1::GetRobotRequest::default())
        .await
        .unwrap_err();
    assert_eq!(e.code(), tonic::Code::Unavailable, "{e}");
    let observed = started.elapsed();
    let progress = {
        let r: Value = http
            .get(s.url("/readyz"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        r
    };
    eprintln!("not-ready checks done {observed:?} after start; then {progress}");

    // a Watch sees the change to SERVING
    let mut watch = health
        .watch(HealthCheckRequest {
            service: VERIFIER.to_string(),
        })
        .await
        .unwrap()
        .into_inner();
    let first = watch.message().await.unwrap().unwrap();
    assert_eq!(
        ServingStatus::try_from(first.status).unwrap(),
        ServingStatus::NotServing
    );

    wait_ready(&s).await;
    eprintln!("ready {:?} after start", started.elapsed());
    let next = tokio::time::timeout(Duration::from_secs(10), watch.message())
        .await
        .expect("the watch reports the change")
        .unwrap()
        .unwrap();
    assert_eq!(
        ServingStatus::try_from(next.status).unwrap(),
        ServingStatus::Serving
    );
    assert_eq!(
        health_status(&mut health, VERIFIER).await,
        ServingStatus::Serving
    );
    assert_eq!(health_status(&mut health, "").await, ServingStatus::Serving);
    let ready: Value = http
        .get(s.url("/readyz"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(ready["status"], "ready", "{ready}");
    assert!(table.0.exists(), "the built table was saved");

    // and now verification works on both transports
    let r = http
        .post(s.url("/v1/verify"))
        .header("content-type", "application/json")
        .body(example_json())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["verdicts"].as_array().map(Vec::len), Some(2), "{body}");
    let g = verifier
        .verify(pb::VerifyRequest::from(&request))
        .await
        .unwrap()
        .into_inner();
    assert_eq!(g.verdicts.len(), 2);
    drop(watch);
    s.stop().await.unwrap();
}

/// While the table loads the overall-server health entry `""` (what
/// `grpc_health_probe` or a Kubernetes gRPC probe checks by default) says
/// NOT_SERVING, like `/readyz`, then SERVING (a regression test: tonic's
/// reporter starts `""` at SERVING).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn overall_health_is_not_serving_while_the_table_builds() {
    let table = TempTable::new();
    let cfg = config(&[
        &format!("table.path={}", table.0.display()),
        "table.grid=default",
    ]);
    let s = start_unready(cfg).await;
    let mut health = HealthClient::new(channel(&s).await);
    let ready = reqwest::get(s.url("/readyz")).await.unwrap();
    assert_eq!(ready.status(), 503, "still loading");
    let overall = health_status(&mut health, "").await;
    wait_ready(&s).await;
    s.stop().await.unwrap();
    assert_eq!(
        overall,
        ServingStatus::NotServing,
        "overall health while /readyz says 503"
    );
}

/// The older reflection protocol (v1alpha), which Python's grpcio-reflection,
/// Postman, evans and older grpcurl builds speak, lists the services and
/// serves the Verifier's file too.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn reflection_v1alpha_is_served() {
    use tonic_reflection::pb::v1alpha::ServerReflectionRequest as AlphaMessage;
    use tonic_reflection::pb::v1alpha::server_reflection_client::ServerReflectionClient as AlphaClient;
    use tonic_reflection::pb::v1alpha::server_reflection_request::MessageRequest as AlphaRequest;
    use tonic_reflection::pb::v1alpha::server_reflection_response::MessageResponse as AlphaResponse;

    let s = start(config(&[])).await;
    let mut client = AlphaClient::new(channel(&s).await);
    let ask = |m: AlphaRequest| {
        tokio_stream::iter(vec![AlphaMessage {
            host: String::new(),
            message_request: Some(m),
        }])
    };
    let r = client
        .server_reflection_info(ask(AlphaRequest::ListServices(String::new())))
        .await
        .expect("v1alpha is routed")
        .into_inner()
        .message()
        .await
        .unwrap()
        .expect("one reply");
    let Some(AlphaResponse::ListServicesResponse(list)) = r.message_response else {
        panic!("expected a service list, got {r:?}");
    };
    let names: Vec<&str> = list.service.iter().map(|s| s.name.as_str()).collect();
    for want in [VERIFIER, HEALTH, "grpc.reflection.v1alpha.ServerReflection"] {
        assert!(names.contains(&want), "{want} in {names:?}");
    }
    let r = client
        .server_reflection_info(ask(AlphaRequest::FileContainingSymbol(
            "reachguard.v1.VerifyRequest".to_string(),
        )))
        .await
        .unwrap()
        .into_inner()
        .message()
        .await
        .unwrap()
        .expect("one reply");
    let Some(AlphaResponse::FileDescriptorResponse(fd)) = r.message_response else {
        panic!("expected a file descriptor, got {r:?}");
    };
    let files = file_names(&fd.file_descriptor_proto);
    assert!(
        files.iter().any(|f| f == "reachguard/v1/verifier.proto"),
        "{files:?}"
    );
    s.stop().await.unwrap();
}
