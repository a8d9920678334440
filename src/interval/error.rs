//! Why an interval could not be built, or an operation has no interval result.

/// Why an interval could not be built or an operation has no interval result.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntervalError {
    /// An endpoint was NaN.
    #[error("interval endpoint is NaN")]
    NaN,
    /// The lower endpoint exceeds the upper one.
    #[error("interval lower endpoint {lo} exceeds upper endpoint {hi}")]
    Inverted {
        /// Lower endpoint given.
        lo: f64,
        /// Upper endpoint given.
        hi: f64,
    },
    /// An interval holding no real number (`[+inf, +inf]` or `[-inf, -inf]`).
    #[error("interval [{lo}, {hi}] contains no real number")]
    NoRealMember {
        /// Lower endpoint given.
        lo: f64,
        /// Upper endpoint given.
        hi: f64,
    },
    /// Division by an interval that contains zero.
    #[error("division by the interval [{lo}, {hi}], which contains zero")]
    DivisionByZero {
        /// Lower endpoint of the divisor.
        lo: f64,
        /// Upper endpoint of the divisor.
        hi: f64,
    },
    /// Square root of an interval that is entirely negative.
    #[error("square root of the negative interval [{lo}, {hi}]")]
    NegativeSqrt {
        /// Lower endpoint of the argument.
        lo: f64,
        /// Upper endpoint of the argument.
        hi: f64,
    },
}
