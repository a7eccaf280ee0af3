//! What the tool prints for a person and for a program: an error chain as
//! one short line, and `--json` objects with their schema version. Kept
//! apart from `cli` and `commands` so that any stage may print without
//! importing the command line.

use anyhow::Result;

/// Version of every command's `--json` output: bumped
/// when a key changes meaning or goes away. Enum values are snake_case
/// words, angles are in degrees under keys ending `_deg`.
///
/// 2: `status --json` (and `reproduce-figure -n --json`) lists each run
/// once, under `points`, with the experiments and labels that use it;
/// `experiments[].points` are `{label, hash}` and `runs_to_compute` a list
/// of hashes (1 repeated every point in all three places).
pub const JSON_SCHEMA_VERSION: u32 = 2;

/// Prints `--json` output: `body` (an object) with `schema_version`, or,
/// with `key`, `{"schema_version": …, key: body}` (a list).
pub fn print_json(key: Option<&str>, body: impl serde::Serialize) -> Result<()> {
    let body = serde_json::to_value(body)?;
    let out = match (key, body) {
        (Some(k), b) => serde_json::json!({ "schema_version": JSON_SCHEMA_VERSION, k: b }),
        (None, serde_json::Value::Object(mut m)) => {
            m.insert("schema_version".into(), JSON_SCHEMA_VERSION.into());
            serde_json::Value::Object(m)
        }
        (None, other) => anyhow::bail!("--json output must be an object, got {other}"),
    };
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

pub use pipeline::errors::describe;
