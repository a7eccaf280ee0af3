//! Parameter overrides from the command line (`--set model.zeta=-0.03`), as
//! Snakemake's `--config` and DVC's `-S`: applied to
//! the manifest after its profile, as one more overlay, so that they are
//! validated like manifest keys (an unknown key is an error that names it)
//! and hashed like them (the resolved spec carries the new value). A point
//! resolved with overrides records them in its result's provenance, and its
//! experiment's profile reads `<profile>+set-<digest>`, so its figures and
//! regression data never pass for the manifest's own.

use crate::ManifestError;
use std::path::Path;

/// `section.key=value` pairs in the order given; a later one of the same
/// key wins.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    pairs: Vec<(Vec<String>, toml::Value, String)>,
}

/// Top-level sections a `--set` may reach: the ones that hold parameters.
const SECTIONS: [&str; 7] = ["model", "grid", "time", "initial", "linear", "sweep", "figure"];

impl Overrides {
    /// Parses `key=value` arguments. The value is TOML (`-0.03`, `128`,
    /// `"fd2-rkc2"`, `[1, 2]`, `{ amplitude = 0.1, seed = 3 }`); a bare word
    /// that is not TOML is taken as a string (`time.scheme=fd2-rkc2`).
    pub fn parse<S: AsRef<str>>(args: &[S]) -> Result<Overrides, ManifestError> {
        let mut pairs = vec![];
        for arg in args {
            let arg = arg.as_ref();
            let bad = |message: String| ManifestError::Parse {
                file: Path::new("--set").to_path_buf(),
                message,
            };
            let Some((key, value)) = arg.split_once('=') else {
                return Err(bad(format!(
                    "`{arg}`: expected section.key=value, e.g. model.zeta=-0.03"
                )));
            };
            let path: Vec<String> = key.trim().split('.').map(|p| p.trim().to_string()).collect();
            if path.len() < 2 || path.iter().any(|p| p.is_empty()) {
                return Err(bad(format!("`{key}`: expected section.key, e.g. model.zeta")));
            }
            if !SECTIONS.contains(&path[0].as_str()) {
                return Err(bad(format!(
                    "`{key}`: `{}` cannot be set; expected a key under one of {}",
                    path[0],
                    SECTIONS.join(", ")
                )));
            }
            let text = value.trim();
            let parsed = format!("v = {text}")
                .parse::<toml::Table>()
                .ok()
                .and_then(|mut t| t.remove("v"))
                .unwrap_or_else(|| toml::Value::String(text.to_string()));
            pairs.push((path, parsed, format!("{}={text}", key.trim())));
        }
        Ok(Overrides { pairs })
    }

    pub fn is_empty(&self) -> bool {
        self.pairs.is_empty()
    }

    /// The overrides as given, `key=value` each.
    pub(crate) fn texts(&self) -> Vec<String> {
        self.pairs.iter().map(|(_, _, t)| t.clone()).collect()
    }

    /// `<profile>+set-<8 hex digits>`: the profile an overridden experiment
    /// is labelled with (figures go to `figures/<that>/`).
    pub fn label(&self, profile: &str) -> String {
        if self.is_empty() {
            return profile.to_string();
        }
        use sha2::Digest;
        let digest = sha2::Sha256::digest(self.texts().join("\n").as_bytes());
        let hex: String = digest[..4].iter().map(|b| format!("{b:02x}")).collect();
        format!("{profile}+set-{hex}")
    }

    /// An override of a key that the sweep varies would be silently
    /// replaced by the sweep's values: refused, naming the axis to set.
    pub(crate) fn check_not_swept(&self, file: &Path, axes: &[crate::sweep::Axis]) -> Result<(), ManifestError> {
        for (path, _, text) in &self.pairs {
            if let [section, key] = &path[..] {
                if axes.iter().any(|a| a.param.section == section && a.param.name == key) {
                    return Err(ManifestError::invalid(
                        file,
                        format!("{section}.{key}"),
                        format!("--set {text}: this manifest sweeps `{key}`; set sweep.{key} instead"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Writes every override into the (profile-overlaid) manifest table.
    pub(crate) fn apply(&self, file: &Path, table: &mut toml::Table) -> Result<(), ManifestError> {
        for (path, value, text) in &self.pairs {
            let mut t = &mut *table;
            for (depth, part) in path[..path.len() - 1].iter().enumerate() {
                let entry = t
                    .entry(part.clone())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()));
                let toml::Value::Table(inner) = entry else {
                    return Err(ManifestError::invalid(
                        file,
                        path[..=depth].join("."),
                        format!("--set {text}: `{}` is not a table", path[..=depth].join(".")),
                    ));
                };
                t = inner;
            }
            t.insert(path[path.len() - 1].clone(), value.clone());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_toml_and_bare_words_are_strings() {
        let o = Overrides::parse(&[
            "model.zeta=-0.03",
            "grid.nz = 128",
            "time.scheme=fd2-rkc2",
            "initial.noise.seed=3",
        ])
        .unwrap();
        let mut t: toml::Table =
            "[model]\nzeta = -0.04\n[initial]\nnoise = { fields = [\"w\"], amplitude = 1e-3, seed = 1 }"
                .parse()
                .unwrap();
        o.apply(Path::new("m.toml"), &mut t).unwrap();
        assert_eq!(t["model"]["zeta"].as_float(), Some(-0.03));
        assert_eq!(t["grid"]["nz"].as_integer(), Some(128));
        assert_eq!(t["time"]["scheme"].as_str(), Some("fd2-rkc2"));
        assert_eq!(t["initial"]["noise"]["seed"].as_integer(), Some(3));
        assert_eq!(t["initial"]["noise"]["amplitude"].as_float(), Some(1e-3));
        assert_eq!(o.label("quick"), o.label("quick"));
        assert!(o.label("quick").starts_with("quick+set-"));
        assert_eq!(Overrides::default().label("quick"), "quick");
    }

    #[test]
    fn bad_overrides_say_what_was_expected() {
        for bad in [
            "zeta=-0.03",
            "model.zeta",
            "experiment.id=x",
            "profiles.quick.grid.nz=3",
            "model..zeta=1",
        ] {
            let e = Overrides::parse(&[bad]).unwrap_err().to_string();
            assert!(e.starts_with("--set: "), "{bad}: {e}");
        }
        let o = Overrides::parse(&["model.zeta.x=1"]).unwrap();
        let mut t: toml::Table = "[model]\nzeta = -0.04".parse().unwrap();
        let e = o.apply(Path::new("m.toml"), &mut t).unwrap_err();
        assert_eq!(e.key(), Some("model.zeta"), "{e}");
    }
}
