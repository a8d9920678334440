//! Lists of numbers as people type them: `0,0.78,-3.14` on the command line
//! (`reachguard dynamics --q`) or in a query string (`GET /v1/cells?q=`).
//! One parser for both; its [`ListError`] names the field or flag it was
//! given and the entry at fault, and each edge words it its own way.

/// Why a list of numbers was refused.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ListError {
    /// An entry is not a number.
    #[error("{field}: value {} is not a number: {text:?}", .index + 1)]
    NotANumber {
        /// The field or flag the list was given for.
        field: String,
        /// The entry, 0-based (the message counts from 1).
        index: usize,
        /// The entry as given, trimmed.
        text: String,
    },
    /// An entry is a number but not finite (`inf`, `NaN`); only
    /// [`parse_finite_list`] refuses these.
    #[error("{field}: value {} must be finite, got {value}", .index + 1)]
    NotFinite {
        /// The field or flag the list was given for.
        field: String,
        /// The entry, 0-based (the message counts from 1).
        index: usize,
        /// The value.
        value: f64,
    },
}

/// Parses the comma-separated numbers of `text` given for `field` (entries
/// trimmed; `inf` and `NaN` are numbers here, for the caller to check):
/// the first entry that is not a number is the error.
pub fn parse_list(field: &str, text: &str) -> Result<Vec<f64>, ListError> {
    parse(field, text, false)
}

/// [`parse_list`] that also refuses infinite and NaN entries: the first
/// entry that is not a finite number is the error.
pub fn parse_finite_list(field: &str, text: &str) -> Result<Vec<f64>, ListError> {
    parse(field, text, true)
}

fn parse(field: &str, text: &str, finite: bool) -> Result<Vec<f64>, ListError> {
    text.split(',')
        .enumerate()
        .map(|(index, s)| {
            let s = s.trim();
            match s.parse::<f64>() {
                Ok(value) if finite && !value.is_finite() => Err(ListError::NotFinite {
                    field: field.to_string(),
                    index,
                    value,
                }),
                Ok(value) => Ok(value),
                Err(_) => Err(ListError::NotANumber {
                    field: field.to_string(),
                    index,
                    text: s.to_string(),
                }),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::{ListError, parse_finite_list, parse_list};

    #[test]
    fn parses_trimmed_entries() {
        assert_eq!(
            parse_list("q", " 1, -2.5 ,3e-1").unwrap(),
            vec![1.0, -2.5, 0.3]
        );
        assert_eq!(parse_finite_list("--q", "0,0.78").unwrap(), vec![0.0, 0.78]);
    }

    #[test]
    fn names_the_field_and_the_entry() {
        let e = parse_list("q", "1, x ,2").unwrap_err();
        assert_eq!(
            e,
            ListError::NotANumber {
                field: "q".into(),
                index: 1,
                text: "x".into()
            }
        );
        assert_eq!(e.to_string(), "q: value 2 is not a number: \"x\"");
        assert!(matches!(
            parse_list("q", "1,,2"),
            Err(ListError::NotANumber { index: 1, .. })
        ));
    }

    #[test]
    fn only_the_finite_parser_refuses_inf_and_nan() {
        let v = parse_list("q", "inf,NaN").unwrap();
        assert!(v[0].is_infinite() && v[1].is_nan());
        let e = parse_finite_list("--q", "1,inf,x").unwrap_err();
        assert_eq!(e.to_string(), "--q: value 2 must be finite, got inf");
        let e = parse_finite_list("--qd", "NaN").unwrap_err();
        assert_eq!(e.to_string(), "--qd: value 1 must be finite, got NaN");
    }
}
