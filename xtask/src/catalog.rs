//! The experiments a directory holds: every `*.toml` manifest in it, loaded
//! and checked up front, so one bad manifest stops a command before anything
//! is computed or written.

use anyhow::{bail, Result};
use spec::{load_manifest, LoadedManifest};
use std::path::Path;

pub struct Catalog {
    pub manifests: Vec<LoadedManifest>,
}

impl Catalog {
    pub fn load(dir: &Path) -> Result<Catalog> {
        let entries =
            std::fs::read_dir(dir).map_err(|e| anyhow::anyhow!("{}: cannot list experiments: {e}", dir.display()))?;
        let mut paths: Vec<_> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        paths.sort();
        let mut manifests: Vec<LoadedManifest> = Vec::with_capacity(paths.len());
        for p in &paths {
            let m = load_manifest(p)?;
            if let Some(other) = manifests.iter().find(|o| o.id() == m.id()) {
                bail!(
                    "{}: key `experiment.id`: \"{}\" is already the id of {}; ids must be unique",
                    p.display(),
                    m.id(),
                    other.path.display()
                );
            }
            manifests.push(m);
        }
        Ok(Catalog { manifests })
    }

    /// `"all"`, or one experiment id.
    pub fn select(&self, which: &str) -> Result<Vec<&LoadedManifest>> {
        if which == "all" {
            return Ok(self.manifests.iter().collect());
        }
        match self.manifests.iter().find(|m| m.id() == which) {
            Some(m) => Ok(vec![m]),
            None => {
                let ids: Vec<&str> = self.manifests.iter().map(|m| m.id()).collect();
                bail!(
                    "no experiment with id \"{which}\"; known: {}",
                    if ids.is_empty() {
                        "none".to_string()
                    } else {
                        ids.join(", ")
                    }
                )
            }
        }
    }
}
