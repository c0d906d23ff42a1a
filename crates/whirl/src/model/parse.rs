//! Conversion of TOML/serde errors into [`InputError`]s that name the field.

use super::locate;
use crate::InputError;

/// Turn a toml deserialisation error into an [`InputError`] with the field
/// path and 1-based line/column taken from the error's span.
pub fn parse_error_to_input_error(e: &toml::de::Error, src: &str, file: &str) -> InputError {
    let (position, field) = match e.span() {
        Some(span) => (
            Some(locate::line_col(src, span.start)),
            locate::path_at(src, span.start),
        ),
        None => (None, String::new()),
    };
    let mut reason = e.message().trim().replace('\n', " ");
    if let Some(span) = e.span() {
        // `key =` with nothing after it: toml reports a quoting problem; say what it is
        let line_start = src[..span.start.min(src.len())]
            .rfind('\n')
            .map(|p| p + 1)
            .unwrap_or(0);
        let line_end = src[line_start..]
            .find('\n')
            .map(|p| line_start + p)
            .unwrap_or(src.len());
        let line = &src[line_start..line_end];
        if let Some((_, value)) = line.split_once('=') {
            let value = value.split('#').next().unwrap_or("").trim();
            if value.is_empty() {
                reason = "missing value after `=`".to_string();
            }
        }
    }
    if reason.starts_with("unknown field") {
        // "unknown field `x`, expected one of `a`, `b`": keep it, it lists the valid names
        reason = format!("{reason} (see docs/model-file.md)");
    }
    InputError {
        file: file.to_string(),
        field,
        position,
        reason,
    }
}
