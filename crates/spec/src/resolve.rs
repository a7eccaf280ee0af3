//! Loading a manifest and resolving it under a profile into an
//! [`Experiment`]: profile overlay (deep merge of tables), sweep expansion,
//! per-point validation.

use crate::manifest::{FigureSection, Manifest};
use crate::toml_errors::toml_error;
use crate::{sweep, validate, ManifestError, Overrides, RunSpec};
use std::path::{Path, PathBuf};

/// The profile used when none is named: small enough for CI and a first try.
pub const DEFAULT_PROFILE: &str = "quick";
/// Profiles every manifest accepts; an absent overlay means the base as
/// written. The base is the paper's configuration; simulation manifests
/// overlay `paper` with the fast scheme and leave `paper-scheme` as the
/// paper's own `fd2-euler` at `dt = 0.05`.
pub(crate) const STANDARD_PROFILES: &[&str] = &["quick", "paper", "paper-scheme"];

/// A parsed manifest with its source, kept for provenance.
#[derive(Clone, Debug)]
pub struct LoadedManifest {
    pub path: PathBuf,
    pub text: String,
    raw: toml::Table,
    pub manifest: Manifest,
}

/// One point of an experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub label: Option<String>,
    pub spec: RunSpec,
    /// Extra checkpoints every this many steps (simulations; not hashed).
    pub checkpoint_every_steps: Option<u64>,
}

/// A manifest resolved under one profile.
#[derive(Clone, Debug)]
pub struct Experiment {
    pub id: String,
    pub title: Option<String>,
    pub paper_figure: Option<String>,
    /// The profile, or `<profile>+set-<digest>` with overrides.
    pub profile: String,
    /// Command-line overrides applied (`key=value`), recorded in provenance.
    pub overrides: Vec<String>,
    pub points: Vec<Point>,
    pub figure: Option<FigureSection>,
    pub manifest_path: PathBuf,
    pub manifest_text: String,
}

fn parse_error(file: &Path, e: impl std::fmt::Display) -> ManifestError {
    ManifestError::Parse {
        file: file.to_path_buf(),
        message: e.to_string().trim_end().to_string(),
    }
}

/// Reads and checks a manifest's shape: TOML syntax, unknown keys, types,
/// required keys, the id, and that every profile's sweep parses.
/// A manifest larger than this is refused before it is parsed: a manifest
/// is a page of TOML, and a path to `/dev/zero` must not be read until
/// memory runs out.
pub(crate) const MAX_MANIFEST_BYTES: u64 = 1 << 20;

fn read_bounded(path: &Path) -> Result<String, ManifestError> {
    // Opened without blocking and checked to be a regular file: a FIFO
    // named `x.toml` in the catalog must not hang every command.
    let bytes = durable::read_capped(path, MAX_MANIFEST_BYTES).map_err(|e| match e.source.kind() {
        std::io::ErrorKind::InvalidInput => ManifestError::Parse {
            file: path.to_path_buf(),
            message: format!("{}; a manifest is a page of TOML in a regular file", e.source),
        },
        _ => ManifestError::Io {
            file: path.to_path_buf(),
            source: e.source,
        },
    })?;
    String::from_utf8(bytes).map_err(|e| ManifestError::Parse {
        file: path.to_path_buf(),
        message: format!("not UTF-8 text ({e})"),
    })
}

pub fn load_manifest(path: &Path) -> Result<LoadedManifest, ManifestError> {
    let text = read_bounded(path)?;
    let manifest: Manifest = toml::from_str(&text).map_err(|e| toml_error(path, &text, e))?;
    let raw: toml::Table = text.parse().map_err(|e| toml_error(path, &text, e))?;
    validate::check_id(path, &manifest.experiment.id)?;
    for name in manifest.profiles.keys() {
        validate::check_profile_name(path, name)?;
    }
    let loaded = LoadedManifest {
        path: path.to_path_buf(),
        text,
        raw,
        manifest,
    };
    // Resolve every profile once now, so that a bad value in any of them is
    // reported at load time rather than when someone first asks for it.
    for p in loaded.profiles() {
        loaded.resolve(&p)?;
    }
    Ok(loaded)
}

/// Deep merge: tables merge key by key, anything else is replaced.
fn overlay(base: &mut toml::Table, top: &toml::Table) {
    for (k, v) in top {
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => overlay(b, t),
            _ => {
                base.insert(k.clone(), v.clone());
            }
        }
    }
}

impl LoadedManifest {
    pub fn id(&self) -> &str {
        &self.manifest.experiment.id
    }

    /// The standard profiles plus any the manifest defines.
    pub fn profiles(&self) -> Vec<String> {
        let mut p: Vec<String> = STANDARD_PROFILES.iter().map(|s| s.to_string()).collect();
        for k in self.manifest.profiles.keys() {
            if !p.contains(k) {
                p.push(k.clone());
            }
        }
        p
    }

    pub fn resolve(&self, profile: &str) -> Result<Experiment, ManifestError> {
        self.resolve_with(profile, &Overrides::default())
    }

    /// [`LoadedManifest::resolve`] with command-line overrides applied after
    /// the profile ([`Overrides`]).
    pub fn resolve_with(&self, profile: &str, set: &Overrides) -> Result<Experiment, ManifestError> {
        let file = self.path.as_path();
        validate::check_profile_name(file, profile)?;
        let mut table = self.raw.clone();
        table.remove("profiles");
        let overlaid = match self.raw.get("profiles").and_then(|p| p.get(profile)) {
            Some(toml::Value::Table(t)) => {
                overlay(&mut table, t);
                true
            }
            _ if STANDARD_PROFILES.contains(&profile) => false,
            _ => {
                return Err(ManifestError::invalid(
                    file,
                    format!("profiles.{profile}"),
                    format!("no such profile; this manifest has {}", self.profiles().join(", ")),
                ))
            }
        };
        let with_profile = |e: ManifestError| match e {
            ManifestError::Invalid { file, key, message, .. } if overlaid => ManifestError::Invalid {
                file,
                key,
                profile: Some(profile.to_string()),
                message,
            },
            other => other,
        };
        set.apply(file, &mut table)?;
        // The overlaid table becomes a typed manifest once; sweep points
        // are set on typed values.
        let base: Manifest = toml::Value::Table(table).try_into().map_err(|e| match set.is_empty() {
            true => parse_error(file, e),
            false => parse_error(file, format!("with --set {}: {e}", set.texts().join(" "))),
        })?;
        let points = match &base.sweep {
            Some(s) => {
                let sweep = sweep::parse(file, s).map_err(with_profile)?;
                set.check_not_swept(file, &sweep.axes)?;
                sweep.points()
            }
            None => vec![sweep::SweepPoint {
                label: None,
                values: vec![],
            }],
        };
        let mut out = Vec::with_capacity(points.len());
        for p in &points {
            let mut m = base.clone();
            sweep::apply(file, &mut m, p).map_err(with_profile)?;
            let spec = validate::run_spec(file, &m).map_err(with_profile)?;
            // Unlabelled sweep points are named by their axis values.
            let label = p.label.clone().or_else(|| {
                (!p.values.is_empty()).then(|| {
                    p.values
                        .iter()
                        .map(|(param, v)| format!("{}={v}", param.name))
                        .collect::<Vec<_>>()
                        .join(",")
                })
            });
            out.push(Point {
                label,
                spec,
                checkpoint_every_steps: validate::checkpoint_every_steps(&m),
            });
        }
        let figure = base.figure.clone();
        if let Some(f) = &figure {
            let specs: Vec<&RunSpec> = out.iter().map(|p| &p.spec).collect();
            validate::check_figure(file, f, &specs).map_err(with_profile)?;
        }
        Ok(Experiment {
            id: self.id().to_string(),
            title: self.manifest.experiment.title.clone(),
            paper_figure: self.manifest.experiment.figure.clone(),
            profile: set.label(profile),
            overrides: set.texts(),
            points: out,
            figure,
            manifest_path: self.path.clone(),
            manifest_text: self.text.clone(),
        })
    }
}
