//! Schema-only types of the OpenAPI document: the shapes the wire types
//! share whose bounds depend on the robot the service runs (one value per
//! joint). Fields name them with `#[schema(value_type = …)]`; the service
//! fills in the robot's numbers when it builds its document
//! ([`crate::service::openapi_document`]), so every joint vector of the contract is bounded in
//! one place.

#![allow(dead_code)] // never constructed: they exist for their schemas

use utoipa::ToSchema;
use utoipa::openapi::RefOr;
use utoipa::openapi::schema::{ArrayBuilder, ObjectBuilder, Schema, Type};

/// One value per joint, base to tip (the service's document sets `minItems`
/// and `maxItems` to the robot's number of joints).
#[derive(ToSchema)]
pub struct JointVector(Vec<f64>);

/// An n×n matrix as n rows of n values (n: the robot's number of joints).
#[derive(ToSchema)]
pub struct JointMatrix(Vec<JointVector>);

/// One polynomial row of a piece: the coefficients `[c0, c1, …]` in
/// ascending powers of the piece's local time, degree at most 7
/// ([`crate::trajectory::MAX_COEFFS`] values).
pub struct Polynomial;

impl utoipa::PartialSchema for Polynomial {
    fn schema() -> RefOr<Schema> {
        ArrayBuilder::new()
            .items(ObjectBuilder::new().schema_type(Type::Number))
            .min_items(Some(1))
            .max_items(Some(crate::trajectory::MAX_COEFFS))
            .description(Some(
                "One polynomial row of a piece: the coefficients `[c0, c1, …]` in ascending powers of the piece's local time (rad/s^k), degree at most 7.",
            ))
            .into()
    }
}

impl ToSchema for Polynomial {}

/// One polynomial per joint (the service's document sets `minItems` and
/// `maxItems` to the robot's number of joints).
#[derive(ToSchema)]
pub struct JointPolynomials(Vec<Polynomial>);

/// One value per joint, each within ±[`crate::robot::MAX_DYNAMICS_INPUT`]
/// (the point evaluation's domain; the service's document sets `minItems`
/// and `maxItems` to the robot's number of joints).
pub struct DynamicsJointVector;

impl utoipa::PartialSchema for DynamicsJointVector {
    fn schema() -> RefOr<Schema> {
        let bound = crate::robot::MAX_DYNAMICS_INPUT;
        ArrayBuilder::new()
            .items(
                ObjectBuilder::new()
                    .schema_type(Type::Number)
                    .minimum(Some(-bound))
                    .maximum(Some(bound)),
            )
            .into()
    }
}

impl ToSchema for DynamicsJointVector {}
