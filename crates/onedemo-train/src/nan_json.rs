//! JSON has no NaN: serde_json writes it as `null`; the records read that
//! back as NaN (NaN marks "undefined", e.g. a normalised score when expert ≤
//! random).

use serde::Deserialize as _;

/// Deserialises a number, reading `null` as NaN.
pub(crate) fn nan_from_null<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// NaN, the value of a field a record written before it existed lacks.
pub(crate) fn nan() -> f64 {
    f64::NAN
}
