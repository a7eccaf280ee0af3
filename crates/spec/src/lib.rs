//! Experiment manifests (TOML, one per figure panel) and what they resolve
//! to: a list of content-addressable run specs plus display settings.
//!
//! The flow is `parse` (typed schema, unknown keys are errors) → overlay the
//! chosen profile and any command-line overrides → expand the sweep → validate each point → build the
//! [`RunSpec`] that a computation consumes and the store hashes.

pub mod error;
pub mod manifest;
pub mod overrides;
pub mod resolve;
pub mod run_spec;
pub mod suggest;
pub mod sweep;
mod toml_errors;
mod validate;

pub use error::ManifestError;
pub use manifest::{FigureKind, FigureSection, Manifest, MarkerSpec};
pub use overrides::Overrides;
pub use resolve::{load_manifest, Experiment, LoadedManifest, Point, DEFAULT_PROFILE};
pub use run_spec::RunSpec;
