//! Benchmarks of a verification through the service (issue #4): the real
//! server in-process on `127.0.0.1:0`, a real reqwest client (REST, HTTP/1.1)
//! and a real tonic client (gRPC unary and one long-lived `VerifyStream`),
//! the requests of `benches/verify.rs`. What the transports add on top of the
//! in-process `verify` is the difference to that bench. Percentiles over
//! many single calls are printed after criterion's runs.

use std::sync::Arc;
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use reachguard::robot::RobotModel;
use reachguard::service::Server;
use reachguard::service::config::ServiceConfig;
use reachguard::service::proto::v1 as pb;
use reachguard::service::proto::v1::verifier_client::VerifierClient;

mod requests {
    include!("support/requests.rs");
}

fn percentiles(name: &str, mut us: Vec<f64>) {
    us.sort_by(f64::total_cmp);
    let p = |q: f64| us[((us.len() - 1) as f64 * q).round() as usize];
    println!(
        "service percentiles {name}: p50 {:.0} µs, p90 {:.0} µs, p99 {:.0} µs, max {:.0} µs ({} calls)",
        p(0.5),
        p(0.9),
        p(0.99),
        us[us.len() - 1],
        us.len()
    );
}

fn bench_service(c: &mut Criterion) {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let model = Arc::new(RobotModel::puma560());
    let spec =
        reachguard::cells::GridSpec::paper(&reachguard::cells::JointDependence::analyse(&model));
    let table = Arc::new(reachguard::cells::CellTable::build(&model, &spec, |_, _| {}).unwrap());
    let config = ServiceConfig::load(None, Vec::<(String, String)>::new(), &[]).unwrap();
    let listener = rt
        .block_on(tokio::net::TcpListener::bind("127.0.0.1:0"))
        .unwrap();
    let addr = listener.local_addr().unwrap();
    rt.spawn(Server::new(config).with_model(model).with_table(table).run(
        listener,
        None,
        std::future::pending(),
    ));
    let http = reqwest::Client::new();
    let url = format!("http://{addr}/v1/verify");
    rt.block_on(async {
        for _ in 0..500 {
            let r = http.get(format!("http://{addr}/readyz")).send().await;
            if r.is_ok_and(|r| r.status() == 200) {
                return;
            }
            tokio::time::sleep(std::time::Duration::from_millis(10)).await;
        }
        panic!("the service did not become ready");
    });
    let mut grpc = rt
        .block_on(VerifierClient::connect(format!("http://{addr}")))
        .unwrap();
    // one long-lived stream, driven request by request
    let (stream_tx, stream_rx) = tokio::sync::mpsc::channel::<pb::VerifyRequest>(1);
    let mut replies = rt
        .block_on(grpc.verify_stream(tokio_stream::wrappers::ReceiverStream::new(stream_rx)))
        .unwrap()
        .into_inner();

    for (name, req) in requests::cases() {
        let json = serde_json::to_string(&req).unwrap();
        let msg = pb::VerifyRequest::from(&req);
        let rest_call = || async {
            let r = http.post(&url).body(json.clone()).send().await.unwrap();
            assert_eq!(r.status(), 200);
            r.bytes().await.unwrap()
        };
        c.bench_function(&format!("rest_{name}"), |b| {
            b.iter(|| rt.block_on(rest_call()))
        });
        c.bench_function(&format!("grpc_{name}"), |b| {
            b.iter(|| rt.block_on(grpc.verify(msg.clone())).unwrap())
        });
        c.bench_function(&format!("stream_{name}"), |b| {
            b.iter(|| {
                rt.block_on(async {
                    stream_tx.send(msg.clone()).await.unwrap();
                    replies.message().await.unwrap().unwrap()
                })
            })
        });
        let time = |f: &mut dyn FnMut()| -> Vec<f64> {
            (0..400)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64() * 1e6
                })
                .collect()
        };
        percentiles(
            &format!("rest_{name}"),
            time(&mut || {
                rt.block_on(rest_call());
            }),
        );
        percentiles(
            &format!("grpc_{name}"),
            time(&mut || {
                rt.block_on(grpc.verify(msg.clone())).unwrap();
            }),
        );
        percentiles(
            &format!("stream_{name}"),
            time(&mut || {
                rt.block_on(async {
                    stream_tx.send(msg.clone()).await.unwrap();
                    replies.message().await.unwrap().unwrap();
                });
            }),
        );
    }
}

criterion_group!(benches, bench_service);
criterion_main!(benches);
