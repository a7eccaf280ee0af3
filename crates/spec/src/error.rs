//! The one error type of manifest handling: every message names the file,
//! the key and what was expected, so a user can fix it without reading code.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum ManifestError {
    #[error("{file}: cannot read: {source}")]
    Io { file: PathBuf, source: std::io::Error },
    /// A TOML syntax or schema error; the message carries line, column and key.
    #[error("{file}: {message}")]
    Parse { file: PathBuf, message: String },
    /// A value that parsed but is not acceptable.
    #[error("{file}: key `{key}`{profile}: {message}", profile = profile_note(.profile))]
    Invalid {
        file: PathBuf,
        key: String,
        profile: Option<String>,
        message: String,
    },
}

fn profile_note(profile: &Option<String>) -> String {
    match profile {
        Some(p) => format!(" (with profile `{p}`)"),
        None => String::new(),
    }
}

impl ManifestError {
    pub(crate) fn invalid(file: &std::path::Path, key: impl Into<String>, message: impl Into<String>) -> Self {
        ManifestError::Invalid {
            file: file.to_path_buf(),
            key: key.into(),
            profile: None,
            message: message.into(),
        }
    }

    /// The key the error is about, where there is one.
    pub fn key(&self) -> Option<&str> {
        match self {
            ManifestError::Invalid { key, .. } => Some(key),
            _ => None,
        }
    }
}
