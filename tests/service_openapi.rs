//! The served OpenAPI document against the service that serves it: every
//! route's live responses — successes and errors, ready and not ready —
//! validate against the schema the document gives for that route and
//! status, and requests that break a rule the schema states are refused by
//! both the schema and the service (a schema-valid example is accepted by
//! both).

mod common;

use common::service::{TempTable, TestServer, config, start, start_unready};
use serde_json::{Value, json};

/// A validator for the schema at `pointer` of `doc` (the whole document is
/// the root, so its `$ref`s resolve).
fn validator(doc: &Value, pointer: &str) -> jsonschema::Validator {
    assert!(
        doc.pointer(pointer).is_some(),
        "the document has no {pointer}"
    );
    let mut root = doc.clone();
    root["$ref"] = json!(format!("#{pointer}"));
    root["$schema"] = json!("https://json-schema.org/draft/2020-12/schema");
    jsonschema::validator_for(&root).unwrap_or_else(|e| panic!("{pointer}: {e}"))
}

/// `~1`-escaped path for a JSON pointer.
fn esc(path: &str) -> String {
    path.replace('~', "~0").replace('/', "~1")
}

/// Asserts that `body` is what the document says `method path` answers with
/// `status`.
fn assert_conforms(doc: &Value, method: &str, path: &str, status: u16, body: &Value) {
    let pointer = format!(
        "/paths/{}/{method}/responses/{status}/content/application~1json/schema",
        esc(path)
    );
    let v = validator(doc, &pointer);
    let errors: Vec<String> = v
        .iter_errors(body)
        .map(|e| format!("{} at {}", e, e.instance_path()))
        .collect();
    assert!(
        errors.is_empty(),
        "{method} {path} → {status}: the body breaks the document:\n{}\nbody: {body}",
        errors.join("\n")
    );
}

fn example() -> Value {
    serde_json::from_str(include_str!("../config/requests/example.json")).unwrap()
}

/// One call: method, path, JSON body (POST) and the status it must get.
struct Call {
    method: &'static str,
    path: &'static str,
    query: &'static str,
    body: Option<Value>,
    status: u16,
}

/// The document the service at `s` serves.
async fn document(http: &reqwest::Client, s: &TestServer) -> Value {
    http.get(s.url("/v1/openapi.json"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_route_answers_as_its_document_says() {
    let s = start(config(&[])).await;
    let http = reqwest::Client::new();
    let doc = document(&http, &s).await;
    let mut with_sets = example();
    with_sets["options"] = json!({ "include_sets": true });
    let mut bad = example();
    bad["state"]["q"] = json!([0.0, 1.0]);
    let calls = [
        Call {
            method: "post",
            path: "/v1/verify",
            query: "",
            body: Some(example()),
            status: 200,
        },
        Call {
            method: "post",
            path: "/v1/verify",
            query: "",
            body: Some(with_sets),
            status: 200,
        },
        Call {
            method: "post",
            path: "/v1/verify",
            query: "",
            body: Some(bad),
            status: 400,
        },
        Call {
            method: "post",
            path: "/v1/verify",
            query: "",
            body: Some(json!({})),
            status: 400,
        },
        Call {
            method: "get",
            path: "/v1/robot",
            query: "",
            body: None,
            status: 200,
        },
        Call {
            method: "post",
            path: "/v1/dynamics",
            query: "",
            body: Some(json!({ "q": [0.0, -0.5, 0.3, 0.0, 0.2, 0.0], "qd": vec![0.1; 6] })),
            status: 200,
        },
        Call {
            method: "post",
            path: "/v1/dynamics",
            query: "",
            body: Some(json!({ "q": [0.0] })),
            status: 400,
        },
        Call {
            method: "get",
            path: "/v1/cells",
            query: "?q=0,-0.5,0.3,0,0.2,0",
            body: None,
            status: 200,
        },
        Call {
            method: "get",
            path: "/v1/cells",
            query: "?q=0,9,0,0,0,0",
            body: None,
            status: 400,
        },
        Call {
            method: "get",
            path: "/healthz",
            query: "",
            body: None,
            status: 200,
        },
        Call {
            method: "get",
            path: "/readyz",
            query: "",
            body: None,
            status: 200,
        },
        Call {
            method: "get",
            path: "/v1/openapi.json",
            query: "",
            body: None,
            status: 200,
        },
    ];
    // the validation can fail: a verdict list that is not one, a verdict
    // without its reason, a joint vector of the wrong length
    let response = validator(
        &doc,
        "/paths/~1v1~1verify/post/responses/200/content/application~1json/schema",
    );
    let good: Value = http
        .post(s.url("/v1/verify"))
        .json(&example())
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(response.is_valid(&good));
    let mut broken = good.clone();
    broken["verdicts"][0]
        .as_object_mut()
        .unwrap()
        .remove("reason");
    assert!(!response.is_valid(&broken));
    let mut short = good.clone();
    short["verdicts"][0]["torque_bounds"]["lo"] = json!([0.0]);
    assert!(!response.is_valid(&short), "a 1-joint torque bound passes");
    let mut answered = std::collections::BTreeSet::new();
    for c in &calls {
        let url = s.url(&format!("{}{}", c.path, c.query));
        let r = match &c.body {
            Some(b) => http.post(url).json(b).send().await.unwrap(),
            None => http.get(url).send().await.unwrap(),
        };
        assert_eq!(
            r.status().as_u16(),
            c.status,
            "{} {}{}",
            c.method,
            c.path,
            c.query
        );
        let body: Value = r.json().await.unwrap();
        assert_conforms(&doc, c.method, c.path, c.status, &body);
        if c.status == 200 {
            answered.insert((c.path, c.method));
        }
    }
    // the metrics are text, as documented
    let r = http.get(s.url("/metrics")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    assert!(
        doc["paths"]["/metrics"]["get"]["responses"]["200"]["content"]["text/plain"].is_object()
    );
    assert!(
        r.headers()["content-type"]
            .to_str()
            .unwrap()
            .starts_with("text/plain")
    );
    assert!(r.text().await.unwrap().contains("reachguard_"));
    answered.insert(("/metrics", "get"));
    // every documented operation was called and answered
    for (path, item) in doc["paths"].as_object().unwrap() {
        for method in item.as_object().unwrap().keys() {
            assert!(
                answered.iter().any(|(p, m)| p == path && m == method),
                "{method} {path} is documented but not exercised"
            );
        }
    }
    s.stop().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn not_ready_answers_as_documented() {
    // a table build (the `default` grid, about 2 s on two cores; no file
    // yet): the service is up and not ready, and answers so at once
    let table = TempTable::new();
    let s = start_unready(config(&[
        &format!("table.path={}", table.0.display()),
        "table.grid=default",
    ]))
    .await;
    let http = reqwest::Client::new();
    let doc: Value = loop {
        if let Ok(r) = http.get(s.url("/v1/openapi.json")).send().await {
            break r.json().await.unwrap();
        }
        tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    };
    let r = http.get(s.url("/readyz")).send().await.unwrap();
    assert_eq!(r.status(), 503);
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["status"], "loading", "{body}");
    assert_conforms(&doc, "get", "/readyz", 503, &body);
    let r = http.get(s.url("/v1/robot")).send().await.unwrap();
    assert_eq!(r.status(), 503);
    assert_conforms(&doc, "get", "/v1/robot", 503, &r.json().await.unwrap());
    let r = http
        .post(s.url("/v1/verify"))
        .json(&example())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 503);
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["code"], "UNAVAILABLE");
    assert_conforms(&doc, "post", "/v1/verify", 503, &body);
    drop(s);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_schema_and_the_service_agree_on_requests() {
    let s = start(config(&[])).await;
    let http = reqwest::Client::new();
    let doc = document(&http, &s).await;
    let request = validator(
        &doc,
        "/paths/~1v1~1verify/post/requestBody/content/application~1json/schema",
    );
    assert!(
        request.is_valid(&example()),
        "the README's example breaks the schema"
    );
    // each edit breaks a rule the schema states; the service refuses it too,
    // naming the field
    type Edit = fn(&mut Value);
    let edits: [(&str, Edit); 9] = [
        ("state.q", |r| r["state"]["q"] = json!(vec![0.0; 5])),
        ("human", |r| {
            r.as_object_mut().unwrap().remove("human");
        }),
        ("candidates", |r| r["candidates"] = json!([])),
        ("committed.pieces", |r| r["committed"]["pieces"] = json!([])),
        ("committed.pieces[0].duration", |r| {
            r["committed"]["pieces"][0]["duration"] = json!(0.0)
        }),
        ("committed.pieces[0].coeffs[0]", |r| {
            r["committed"]["pieces"][0]["coeffs"][0] = json!(vec![0.0; 9])
        }),
        ("human.v_max", |r| r["human"]["v_max"] = json!(1.0)),
        ("human.light_curtains[0].normal", |r| {
            r["human"]["light_curtains"][0]["normal"] = json!([1.0, 0.0])
        }),
        ("state.extra", |r| r["state"]["extra"] = json!(1)),
    ];
    for (field, edit) in edits {
        let mut r = example();
        edit(&mut r);
        assert!(!request.is_valid(&r), "{field}: the schema accepts it");
        let resp = http
            .post(s.url("/v1/verify"))
            .json(&r)
            .send()
            .await
            .unwrap();
        assert_eq!(resp.status(), 400, "{field}: the service accepts it");
        let body: Value = resp.json().await.unwrap();
        assert!(
            body["field"]
                .as_str()
                .unwrap()
                .starts_with(field.split('.').next().unwrap()),
            "{field}: {body}"
        );
    }
    // a rule the schema cannot state: continuity at the join
    let mut r = example();
    r["candidates"][0]["trajectory"]["pieces"][0]["coeffs"][0][0] = json!(1.5);
    assert!(request.is_valid(&r), "continuity is not a schema rule");
    let resp = http
        .post(s.url("/v1/verify"))
        .json(&r)
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 400);
    s.stop().await.unwrap();
}
