//! Turning `toml` errors into [`ManifestError`]s that name the dotted key.

use crate::ManifestError;
use std::path::Path;

fn is_bare_key(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// The last bare key on the left of an `=` that ends `lhs`.
fn key_before_equals(lhs: &str) -> Option<&str> {
    let lhs = lhs.trim_end().strip_suffix('=')?.trim_end();
    lhs.rsplit(|c: char| c == ',' || c == '{' || c.is_whitespace())
        .next()
        .filter(|k| is_bare_key(k))
}

/// The dotted key a TOML error points at, recovered from its span: the
/// enclosing `[table]` header, inline-table names on the line, and the key.
/// `toml` reports a line and column but not the path, and "unknown field
/// `figure`" is much clearer as `profiles.quick.figure`.
pub(crate) fn key_path_at(text: &str, span: std::ops::Range<usize>, message: &str) -> Option<String> {
    let start = span.start.min(text.len());
    let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
    let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
    let line = &text[line_start..line_end];
    let col = start - line_start;
    let quoted = message.split('`').nth(1).filter(|k| is_bare_key(k));
    let trimmed = line.trim();
    if trimmed.starts_with('[') {
        // The error is about a whole table (say, a missing field).
        let header = trimmed.trim_matches(|c| c == '[' || c == ']').trim();
        return Some(match quoted {
            Some(k) if message.starts_with("missing field") => format!("{header}.{k}"),
            _ => header.to_string(),
        });
    }
    let header = text[..line_start]
        .lines()
        .rev()
        .map(str::trim)
        .find(|l| l.starts_with('['))
        .map(|l| l.trim_matches(|c| c == '[' || c == ']').trim().to_string());
    let before = &line[..col];
    let mut parts: Vec<String> = header.into_iter().collect();
    // `name = {` openings before the error column name inline tables.
    let mut rest = before;
    while let Some(i) = rest.find('{') {
        if let Some(name) = key_before_equals(&rest[..i]) {
            parts.push(name.to_string());
        }
        rest = &rest[i + 1..];
    }
    let here = text.get(span)?;
    // An element of an array on this line (`fields = ["w", "theta"]`)
    // belongs to the key before the array's opening bracket.
    let open_array = before.rfind('[').filter(|&i| !before[i..].contains(']'));
    let key = if is_bare_key(here) && !before.trim_end().ends_with('=') {
        here.to_string()
    } else if let Some(k) = key_before_equals(before) {
        k.to_string()
    } else {
        key_before_equals(&before[..open_array?])?.to_string()
    };
    parts.push(key);
    Some(parts.join("."))
}

/// Error text longer than this is cut (deeply nested TOML can make the
/// parser's message hundreds of kilobytes).
const MAX_MESSAGE: usize = 400;

fn bounded(s: &str) -> String {
    if s.len() <= MAX_MESSAGE {
        return s.to_string();
    }
    let cut = (0..=MAX_MESSAGE).rev().find(|&i| s.is_char_boundary(i)).unwrap_or(0);
    format!("{} … ({} more bytes)", &s[..cut], s.len() - cut)
}

/// "; did you mean `lambda`?" for serde's "unknown field `lamda`, expected
/// one of `E`, …, `lambda`, …" (or "expected `a` or `b`").
fn unknown_key_hint(message: &str) -> String {
    let Some(rest) = message.strip_prefix("unknown field `") else {
        return String::new();
    };
    let Some((typed, expected)) = rest.split_once('`') else {
        return String::new();
    };
    let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    crate::suggest::did_you_mean(typed, &candidates)
}

/// A TOML syntax or schema error, with the dotted key when it can be found.
pub(crate) fn toml_error(file: &Path, text: &str, e: toml::de::Error) -> ManifestError {
    let key = e
        .span()
        .and_then(|sp| key_path_at(text, sp, e.message()))
        .map(|k| bounded(&k));
    // Each line of the parser's report cut to length.
    let report = e.to_string();
    let message = report.trim_end().lines().map(bounded).collect::<Vec<_>>().join("\n");
    match key {
        Some(k) => {
            // The report ends with the message the first line already
            // gives: keep only where it is (line, column, the source line).
            let place = report
                .trim_end()
                .strip_suffix(e.message().trim_end())
                .unwrap_or(&report)
                .trim_end()
                .lines()
                .map(bounded)
                .collect::<Vec<_>>()
                .join("\n");
            let hint = unknown_key_hint(e.message());
            ManifestError::Parse {
                file: file.to_path_buf(),
                message: format!("key `{k}`: {}{hint}\n{place}", bounded(e.message())),
            }
        }
        None => ManifestError::Parse {
            file: file.to_path_buf(),
            message,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key_of(src: &str) -> Option<String> {
        let e = toml::from_str::<crate::Manifest>(src).unwrap_err();
        key_path_at(src, e.span().unwrap(), e.message())
    }

    #[test]
    fn schema_errors_name_the_dotted_key() {
        let head = "[experiment]\nid = \"x\"\n";
        assert_eq!(
            key_of(&format!("{head}[model]\ncolour = 1\n")).as_deref(),
            Some("model.colour")
        );
        assert_eq!(
            key_of(&format!("{head}[model]\nzeta = \"a\"\n")).as_deref(),
            Some("model.zeta")
        );
        assert_eq!(
            key_of(&format!("{head}[profiles.quick]\ngrid = {{ nz = 4, nzz = 10 }}\n")).as_deref(),
            Some("profiles.quick.grid.nzz")
        );
        assert_eq!(
            key_of("[experiment]\ntitle = \"t\"\n").as_deref(),
            Some("experiment.id")
        );
        assert_eq!(
            key_of(&format!("{head}[simulation]\nsteps = 1\n")).as_deref(),
            Some("simulation")
        );
        // A bad element of an array, in an inline table and in a table.
        assert_eq!(
            key_of(&format!(
                "{head}[initial]\nnoise = {{ fields = [\"w\", \"theta\"], amplitude = 1e-3, seed = 1 }}\n"
            ))
            .as_deref(),
            Some("initial.noise.fields")
        );
        assert_eq!(
            key_of(&format!(
                "{head}[[initial.modes]]\nfield = \"x\"\namplitude = 1.0\nm = 1\nn = 0\n"
            ))
            .as_deref(),
            Some("initial.modes.field")
        );
    }
}
