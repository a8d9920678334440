//! The helpers every conversion uses: the JSON path of a field inside its
//! parent, required and optional message fields, lists, fixed 3-vectors,
//! counts and optional joint vectors — each refusing in the JSON parser's
//! words (`docs/contract.md` §8, where proto and JSON differ).

use crate::service::proto::v1 as pb;
use crate::verify::ValidationError;

/// Why a message does not convert: the JSON path of the field and what is
/// wrong (the request side answers it as `INVALID_ARGUMENT`).
pub type ConvertError = ValidationError;

/// `prefix.field` (or `prefix` for an error about the whole value).
pub(super) fn within(prefix: &str, e: ConvertError) -> ConvertError {
    let field = if e.field.is_empty() {
        prefix.to_string()
    } else if e.field.starts_with('[') {
        format!("{prefix}{}", e.field)
    } else {
        format!("{prefix}.{}", e.field)
    };
    ConvertError::new(field, e.message)
}

/// Converts every element, an error naming its index (`[i].field`).
pub(super) fn each<M, T>(items: Vec<M>) -> Result<Vec<T>, ConvertError>
where
    T: TryFrom<M, Error = ConvertError>,
{
    items
        .into_iter()
        .enumerate()
        .map(|(i, m)| T::try_from(m).map_err(|e| within(&format!("[{i}]"), e)))
        .collect()
}

/// Converts a required message field (`field` names it when absent).
pub(super) fn required<M, T>(field: &str, m: Option<M>) -> Result<T, ConvertError>
where
    T: TryFrom<M, Error = ConvertError>,
{
    let m = m.ok_or_else(|| ConvertError::new(field, format!("missing field `{field}`")))?;
    T::try_from(m).map_err(|e| within(field, e))
}

/// Converts an optional message field.
pub(super) fn optional<M, T>(field: &str, m: Option<M>) -> Result<Option<T>, ConvertError>
where
    T: TryFrom<M, Error = ConvertError>,
{
    m.map(|m| T::try_from(m).map_err(|e| within(field, e)))
        .transpose()
}

/// A fixed 3-vector, refused in the JSON parser's words when it has another
/// length.
pub(super) fn vec3(field: &str, v: Vec<f64>) -> Result<[f64; 3], ConvertError> {
    let len = v.len();
    <[f64; 3]>::try_from(v).map_err(|_| {
        ConvertError::new(
            field,
            format!("invalid length {len}, expected an array of length 3"),
        )
    })
}

/// A count that must fit the platform's `usize`.
pub(super) fn to_usize(field: &str, x: u64) -> Result<usize, ConvertError> {
    usize::try_from(x).map_err(|_| ConvertError::new(field, format!("{x} does not fit in usize")))
}

/// A count as its message value (saturating: never reached by the counts the
/// service reports).
pub(super) fn to_u64(x: usize) -> u64 {
    u64::try_from(x).unwrap_or(u64::MAX)
}

/// An optional joint vector as its message.
pub(super) fn joint_vector(v: &Option<Vec<f64>>) -> Option<pb::JointVector> {
    v.as_ref().map(|values| pb::JointVector {
        values: values.clone(),
    })
}

/// An optional joint vector from its message.
pub(super) fn joint_values(m: Option<pb::JointVector>) -> Option<Vec<f64>> {
    m.map(|pb::JointVector { values }| values)
}
