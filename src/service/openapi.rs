//! The OpenAPI 3.1 document of the REST API, served at `GET /v1/openapi.json`.
//!
//! Derived, not written: the schemas come from the wire types themselves
//! (`#[derive(utoipa::ToSchema)]` on [`crate::verify::VerifyRequest`],
//! [`crate::verify::VerifyResponse`], [`super::RobotInfo`], … — field
//! descriptions are their doc comments, `required` follows serde's
//! defaults), and the paths from the routes the router really serves
//! (`#[utoipa::path]` on each handler, collected by the same
//! `OpenApiRouter` that builds the router, [`super::rest`]). A field added to
//! a wire type is in the document by construction.
//!
//! What depends on the running service is filled in by [`for_service`]:
//! every joint vector (`JointVector`, `JointMatrix`, `JointPolynomials`)
//! has exactly the robot's number of joints, `/v1/cells`' `q` lies within
//! the joint limits, and the verifier's settings bound a request
//! (`verifier.max_candidates`, `verifier.max_pieces`, `verifier.max_horizon`,
//! the floors `verifier.floors.*`), the robot file's `[state_uncertainty]`
//! bounds a request's `state_uncertainty` per joint, and the drive's clock
//! its `state.sample_phase` (0 only; required when not synchronised). Rules
//! a schema cannot state — continuity
//! at the joins of a trajectory, a candidate starting where `committed`
//! ends, a candidate with neither trajectory nor stop, a unit curtain normal,
//! a PID robot's required `state.integral` — are the service's to check and
//! are named in `docs/operations.md` ("The OpenAPI document") and
//! `docs/contract.md` §7a.
//!
//! Conventions: all units SI (rad, rad/s, rad/s², N·m, m, s, kg·m²); times in
//! a verify request are relative to `t_k`.

use serde_json::{Value, json};
use utoipa::OpenApi;

use super::config::ServiceConfig;
use crate::robot::RobotModel;

/// The document's fixed part: metadata and the schema-only components.
#[derive(OpenApi)]
#[openapi(
    info(
        title = "reachguard",
        description = "Online formal safety verification of robot motions under computed-torque control, with reachable sets (Pereira & Althoff, ICRA 2015). The REST API mirrors the gRPC service `reachguard.v1`, served on the same port (or REST on its own port when `server.rest_listen` is set). All units SI (rad, rad/s, rad/s², N·m, m, s); times in a verify request are relative to t_k, the instant the state was measured.",
        license(name = "Apache-2.0", identifier = "Apache-2.0"),
    ),
    components(schemas(
        crate::schema::JointVector,
        crate::schema::JointMatrix,
        crate::schema::JointPolynomials,
        crate::schema::Polynomial,
        crate::schema::DynamicsJointVector,
    ))
)]
struct ApiDoc;

/// The fixed part the router starts from.
pub(crate) fn base() -> utoipa::openapi::OpenApi {
    ApiDoc::openapi()
}

/// A JSON pointer into the document with what to set there.
struct Bound {
    pointer: &'static str,
    set: Value,
}

/// What the running service adds to a pointer's object: the robot's joint
/// counts and limits and the verifier's settings.
fn bounds(model: &RobotModel, config: &ServiceConfig) -> Vec<Bound> {
    let n = model.dof();
    let v = &config.verifier;
    let joints = json!({ "minItems": n, "maxItems": n });
    let limits: Vec<Value> = model
        .links
        .iter()
        .map(|l| json!({ "type": "number", "minimum": l.limits.q_min, "maximum": l.limits.q_max }))
        .collect();
    vec![
        Bound {
            pointer: "/components/schemas/JointVector",
            set: joints.clone(),
        },
        Bound {
            pointer: "/components/schemas/JointMatrix",
            set: joints.clone(),
        },
        Bound {
            pointer: "/components/schemas/JointPolynomials",
            set: joints.clone(),
        },
        Bound {
            pointer: "/components/schemas/DynamicsJointVector",
            set: joints,
        },
        Bound {
            pointer: "/components/schemas/VerifyRequest/properties/candidates",
            set: json!({ "minItems": 1, "maxItems": v.max_candidates }),
        },
        Bound {
            pointer: "/components/schemas/Trajectory/properties/pieces",
            set: json!({ "maxItems": v.max_pieces }),
        },
        Bound {
            pointer: "/components/schemas/Piece/properties/duration",
            set: json!({ "maximum": v.max_horizon }),
        },
        Bound {
            pointer: "/components/schemas/Human/properties/v_max",
            set: json!({ "minimum": v.floors.v_max }),
        },
        Bound {
            pointer: "/components/schemas/Human/properties/response_time",
            set: json!({ "minimum": v.floors.response_time }),
        },
        Bound {
            pointer: "/components/schemas/VerifyRequest/properties/state_uncertainty",
            set: uncertainty_floors(&model.state_uncertainty),
        },
        Bound {
            // only a phase of 0 is verified yet (docs/contract.md, "What the
            // drive must do"); a drive that is not synchronised must state it
            pointer: "/components/schemas/MeasuredState/properties/sample_phase",
            set: json!({ "minimum": 0.0, "maximum": 0.0 }),
        },
        Bound {
            pointer: "/paths/~1v1~1cells/get/parameters/0/schema",
            set: json!({
                "type": "array",
                "items": { "type": "number" },
                "prefixItems": limits,
                "minItems": n,
                "maxItems": n,
            }),
        },
    ]
}

/// A request's `state_uncertainty` with the robot file's floors as per-joint
/// minimums (`prefixItems`): the service refuses less. Inline, not on the
/// shared `StateUncertainty` component, which responses use too.
fn uncertainty_floors(floor: &crate::robot::StateUncertainty) -> Value {
    let per_joint = |least: &[f64]| {
        let items: Vec<Value> = least
            .iter()
            .map(|&x| json!({ "type": "number", "minimum": x }))
            .collect();
        json!({
            "type": "array",
            "items": { "type": "number" },
            "prefixItems": items,
            "minItems": least.len(),
            "maxItems": least.len(),
        })
    };
    json!({
        "type": "object",
        "description": "Half-widths of the measurement error of the state, at least the robot file's [state_uncertainty] per joint (absent: those).",
        "required": ["q", "qd"],
        "additionalProperties": false,
        "properties": {
            "q": per_joint(&floor.q),
            "qd": per_joint(&floor.qd),
        },
    })
}

/// Merges `set` into the object at `pointer` of `doc`; `false` when the
/// document has no such object (a debug route left out, or a bug the tests
/// catch).
fn apply(doc: &mut Value, pointer: &str, set: &Value) -> bool {
    let Some(target) = doc.pointer_mut(pointer) else {
        return false;
    };
    // a nullable field is `{"type": [..., "null"]}` or `{"oneOf": [{"type":"null"}, X]}`
    let target = match target.get("oneOf").and_then(Value::as_array).map(Vec::len) {
        Some(_) => {
            let Some(inner) = target["oneOf"].as_array_mut().and_then(|alts| {
                alts.iter_mut()
                    .find(|a| a.get("type") != Some(&json!("null")))
            }) else {
                return false;
            };
            inner
        }
        None => target,
    };
    match (target.as_object_mut(), set.as_object()) {
        (Some(t), Some(s)) => {
            // a `$ref` target is replaced by the bounded schema
            if s.contains_key("type") {
                t.remove("$ref");
            }
            for (k, v) in s {
                t.insert(k.clone(), v.clone());
            }
            true
        }
        _ => false,
    }
}

/// The document of the routes collected in `doc` for `model` under `config`.
pub(crate) fn for_service(
    doc: utoipa::openapi::OpenApi,
    model: &RobotModel,
    config: &ServiceConfig,
) -> Value {
    let mut v = serde_json::to_value(&doc).unwrap_or_else(|_| json!({}));
    v["info"]["version"] = json!(env!("CARGO_PKG_VERSION"));
    v["jsonSchemaDialect"] = json!("https://spec.openapis.org/oas/3.1/dialect/base");
    if !model.controller.synchronised
        && let Some(required) = v
            .pointer_mut("/components/schemas/MeasuredState/required")
            .and_then(Value::as_array_mut)
    {
        required.push(json!("sample_phase"));
    }
    for b in bounds(model, config) {
        // the debug routes are only in the document when they are served
        let served = config.server.debug_routes || !b.pointer.starts_with("/paths/~1v1~1cells");
        if served && !apply(&mut v, b.pointer, &b.set) {
            tracing::warn!(
                pointer = b.pointer,
                "OpenAPI: no such object to bound (the document is less strict than the service)"
            );
        }
    }
    v
}

/// The OpenAPI 3.1 document that a service for `model` under `config`
/// serves at `GET /v1/openapi.json` (the same function builds both).
pub fn openapi_document(model: &RobotModel, config: &ServiceConfig) -> Value {
    let doc = super::rest::api(config.server.debug_routes).into_openapi();
    for_service(doc, model, config)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn puma() -> Value {
        openapi_document(&RobotModel::puma560(), &ServiceConfig::default())
    }

    /// The component schema `name`.
    fn schema<'a>(doc: &'a Value, name: &str) -> &'a Value {
        doc["components"]["schemas"]
            .get(name)
            .unwrap_or_else(|| panic!("no schema {name}"))
    }

    /// Every `$ref` under `v`.
    fn refs<'a>(v: &'a Value, out: &mut Vec<&'a str>) {
        match v {
            Value::Object(m) => {
                for (k, x) in m {
                    if k == "$ref" {
                        out.push(x.as_str().expect("$ref is a string"));
                    } else {
                        refs(x, out);
                    }
                }
            }
            Value::Array(a) => a.iter().for_each(|x| refs(x, out)),
            _ => {}
        }
    }

    #[test]
    fn document_is_openapi_3_1() {
        let doc = puma();
        assert!(doc["openapi"].as_str().unwrap().starts_with("3.1"));
        assert_eq!(doc["info"]["title"], "reachguard");
        assert_eq!(doc["info"]["version"], env!("CARGO_PKG_VERSION"));
        assert_eq!(doc["info"]["license"]["identifier"], "Apache-2.0");
    }

    #[test]
    fn every_route_is_present_with_its_method() {
        let doc = puma();
        let routes = [
            ("/v1/verify", "post"),
            ("/v1/robot", "get"),
            ("/v1/dynamics", "post"),
            ("/v1/cells", "get"),
            ("/healthz", "get"),
            ("/readyz", "get"),
            ("/metrics", "get"),
            ("/v1/openapi.json", "get"),
        ];
        let paths = doc["paths"].as_object().unwrap();
        assert_eq!(paths.len(), routes.len(), "{:?}", paths.keys());
        for (path, method) in routes {
            let op = &doc["paths"][path][method];
            assert!(
                op["responses"]["200"].is_object(),
                "{method} {path}: no 200"
            );
            assert!(
                op["operationId"].is_string(),
                "{method} {path}: no operationId"
            );
        }
        for code in ["400", "503", "504", "500"] {
            assert!(doc["paths"]["/v1/verify"]["post"]["responses"][code].is_object());
        }
        // without the debug routes, the document leaves them out too
        let mut cfg = ServiceConfig::default();
        cfg.server.debug_routes = false;
        let lean = openapi_document(&RobotModel::puma560(), &cfg);
        let lean_paths = lean["paths"].as_object().unwrap();
        assert!(!lean_paths.contains_key("/v1/dynamics"));
        assert!(!lean_paths.contains_key("/v1/cells"));
        assert_eq!(lean_paths.len(), routes.len() - 2);
    }

    #[test]
    fn every_ref_resolves_and_every_bound_applies() {
        let doc = puma();
        let schemas = doc["components"]["schemas"].as_object().unwrap();
        let mut found = Vec::new();
        refs(&doc, &mut found);
        assert!(found.len() > 20);
        for r in &found {
            let name = r
                .strip_prefix("#/components/schemas/")
                .unwrap_or_else(|| panic!("unexpected $ref {r}"));
            assert!(schemas.contains_key(name), "dangling $ref {r}");
        }
        for name in schemas.keys() {
            let target = format!("#/components/schemas/{name}");
            assert!(found.contains(&target.as_str()), "unused schema {name}");
        }
        let mut raw = serde_json::to_value(super::super::rest::api(true).into_openapi()).unwrap();
        for b in bounds(&RobotModel::puma560(), &ServiceConfig::default()) {
            assert!(
                apply(&mut raw, b.pointer, &b.set),
                "{} does not apply",
                b.pointer
            );
        }
    }

    #[test]
    fn joint_vectors_carry_the_robot() {
        let doc = puma();
        let jv = schema(&doc, "JointVector");
        assert_eq!(jv["minItems"], 6);
        assert_eq!(jv["maxItems"], 6);
        assert_eq!(schema(&doc, "JointPolynomials")["maxItems"], 6);
        let poly = schema(&doc, "Polynomial");
        assert_eq!(
            (poly["minItems"].as_u64(), poly["maxItems"].as_u64()),
            (Some(1), Some(8))
        );
        // every per-joint field refers to the one bounded schema
        let ms = schema(&doc, "MeasuredState");
        assert_eq!(
            ms["properties"]["q"]["$ref"],
            "#/components/schemas/JointVector"
        );
        let q = &doc["paths"]["/v1/cells"]["get"]["parameters"][0];
        assert_eq!(q["name"], "q");
        assert_eq!(q["in"], "query");
        assert_eq!(q["schema"]["prefixItems"].as_array().unwrap().len(), 6);
        let model = RobotModel::puma560();
        assert_eq!(
            q["schema"]["prefixItems"][1]["minimum"],
            model.links[1].limits.q_min
        );
        // a 7-joint robot file gets 7
        let mut seven = model.clone();
        seven.links.push(seven.links[5].clone());
        let d7 = openapi_document(&seven, &ServiceConfig::default());
        assert_eq!(schema(&d7, "JointVector")["maxItems"], 7);
    }

    #[test]
    fn settings_bound_the_request() {
        let mut cfg = ServiceConfig::default();
        cfg.verifier.max_candidates = 5;
        cfg.verifier.floors.v_max = 2.5;
        let doc = openapi_document(&RobotModel::puma560(), &cfg);
        let cands = &schema(&doc, "VerifyRequest")["properties"]["candidates"];
        assert_eq!(cands["maxItems"], 5);
        assert_eq!(cands["minItems"], 1);
        let required: Vec<&str> = schema(&doc, "VerifyRequest")["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_str().unwrap())
            .collect();
        for f in ["state", "committed", "candidates", "human"] {
            assert!(required.contains(&f), "{f} is not required: {required:?}");
        }
        assert!(!required.contains(&"options"));
        let vmax = serde_json::to_string(&schema(&doc, "Human")["properties"]["v_max"]).unwrap();
        assert!(vmax.contains("\"minimum\":2.5"), "{vmax}");
        assert_eq!(
            schema(&doc, "Human")["required"],
            json!(["light_curtains"]),
            "light_curtains is required, the rest defaults to the floors"
        );
    }

    #[test]
    fn reason_enum_matches_the_rust_type() {
        use crate::verify::Reason;
        let doc = puma();
        let documented = &schema(&doc, "Reason")["enum"];
        let all = [
            Reason::Ok,
            Reason::Collision,
            Reason::JointLimit,
            Reason::VelocityLimit,
            Reason::TorqueLimit,
            Reason::NoStop,
            Reason::SamplingLimit,
        ];
        assert_eq!(documented, &serde_json::to_value(all).unwrap());
    }

    #[test]
    fn descriptions_come_from_the_doc_comments() {
        let doc = puma();
        let d = schema(&doc, "LightCurtain")["properties"]["since_interrupted"]["description"]
            .as_str()
            .unwrap_or_default()
            .to_string();
        assert!(d.contains("latched"), "{d}");
        let v = schema(&doc, "Verdict")["properties"]["clearance"].to_string();
        assert!(v.contains("sound lower bound"), "{v}");
    }
}
