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
    pub(crate) fn select(&self, which: &str) -> Result<Vec<&LoadedManifest>> {
        self.select_many(std::slice::from_ref(&which))
    }

    /// Several targets, each `all`, an experiment id or a glob over ids
    /// (`'fig2*'`, `fig1?`): the experiments in catalog order, each once. A
    /// target that names nothing is an error (a typo must not pass as
    /// "nothing to do").
    pub(crate) fn select_many<S: AsRef<str>>(&self, targets: &[S]) -> Result<Vec<&LoadedManifest>> {
        if targets.is_empty() {
            bail!("no target given: name an experiment id, a glob such as 'fig2*', or `all`");
        }
        let mut chosen = vec![false; self.manifests.len()];
        for t in targets {
            let t = t.as_ref();
            let hits: Vec<usize> = if t == "all" {
                (0..self.manifests.len()).collect()
            } else if t.contains(['*', '?', '[']) {
                let pattern = glob::Pattern::new(t).map_err(|e| anyhow::anyhow!("target {t:?}: not a glob ({e})"))?;
                (0..self.manifests.len())
                    .filter(|&i| pattern.matches(self.manifests[i].id()))
                    .collect()
            } else {
                (0..self.manifests.len())
                    .filter(|&i| self.manifests[i].id() == t)
                    .collect()
            };
            if hits.is_empty() {
                let ids: Vec<&str> = self.manifests.iter().map(|m| m.id()).collect();
                let close = spec::suggest::close_to(t, &ids);
                if !close.is_empty() && !t.contains(['*', '?', '[']) {
                    bail!(
                        "no experiment with id \"{t}\"; did you mean {}? (`cargo xtask list` shows all {})",
                        close.join(" or "),
                        ids.len()
                    );
                }
                bail!(
                    "{}; known: {}",
                    if t.contains(['*', '?', '[']) {
                        format!("no experiment id matches \"{t}\"")
                    } else {
                        format!("no experiment with id \"{t}\"")
                    },
                    if ids.is_empty() {
                        "none".to_string()
                    } else {
                        ids.join(", ")
                    }
                )
            }
            for i in hits {
                chosen[i] = true;
            }
        }
        Ok(self
            .manifests
            .iter()
            .zip(chosen)
            .filter_map(|(m, c)| c.then_some(m))
            .collect())
    }
}
