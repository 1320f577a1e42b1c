//! Why a cloud cannot be written in a format.

use std::fmt;

/// A cloud that a format cannot hold; nothing was written.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum EncodeError {
    /// More points (or attributes) than the format's 32-bit counts hold.
    TooMany {
        /// What: `"points"`, `"attributes"`.
        what: &'static str,
        /// How many there are.
        count: usize,
        /// The format's name.
        format: &'static str,
    },
    /// An integer attribute's value beyond 32 bits.
    IntTooWide {
        /// The attribute.
        attribute: String,
        /// The value.
        value: i64,
    },
    /// An attribute the format has no place or type for.
    Attribute {
        /// The attribute.
        attribute: String,
        /// Why it does not fit, as a phrase: "has no RealFlow BIN channel".
        why: String,
    },
    /// An attribute's length disagrees with the point count.
    Length {
        /// The attribute.
        attribute: String,
        /// Its values.
        values: usize,
        /// The points.
        points: usize,
        /// Its components.
        components: usize,
    },
    /// The compressor failed.
    Compress(String),
    /// A format aerate reads but does not write (Mantaflow `.uni`).
    Unsupported(String),
}

impl EncodeError {
    /// An attribute that does not fit, for a reason.
    pub(crate) fn attribute(attribute: &str, why: impl Into<String>) -> Self {
        EncodeError::Attribute {
            attribute: attribute.to_owned(),
            why: why.into(),
        }
    }

    /// An integer beyond 32 bits.
    pub(crate) fn int_too_wide(attribute: &str, value: i64) -> Self {
        EncodeError::IntTooWide {
            attribute: attribute.to_owned(),
            value,
        }
    }
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EncodeError::TooMany {
                what,
                count,
                format,
            } => write!(f, "{count} {what} are too many for {format} (2^31 at most)"),
            EncodeError::IntTooWide { attribute, value } => {
                write!(
                    f,
                    "attribute `{attribute}` value {value} does not fit 32 bits"
                )
            }
            EncodeError::Attribute { attribute, why } => write!(f, "attribute `{attribute}` {why}"),
            EncodeError::Length {
                attribute,
                values,
                points,
                components,
            } => write!(
                f,
                "attribute `{attribute}` has {values} values for {points} particles of {components} components"
            ),
            EncodeError::Compress(e) => write!(f, "cannot compress: {e}"),
            EncodeError::Unsupported(why) => f.write_str(why),
        }
    }
}

impl std::error::Error for EncodeError {}
