//! Conversion of TOML/serde errors into [`InputError`]s that name the field.

use super::locate;
use crate::InputError;

/// Turn a toml deserialisation error into an [`InputError`] with the field
/// path and 1-based line/column taken from the error's span.
pub fn parse_error_to_input_error(e: &toml::de::Error, src: &str, file: &str) -> InputError {
    let (position, field) = match e.span() {
        Some(span) => (Some(locate::line_col(src, span.start)), locate::path_at(src, span.start)),
        None => (None, String::new()),
    };
    let mut reason = e.message().trim().replace('\n', " ");
    if reason.starts_with("unknown field") {
        // "unknown field `x`, expected one of `a`, `b`": keep it, it lists the valid names
        reason = format!("{reason} (see docs/model-file.md)");
    }
    InputError { file: file.to_string(), field, position, reason }
}
