//! `[sweep]`: parameter axes that expand one manifest into many run specs.
//!
//! ```toml
//! [sweep]
//! mode = "zip"                      # or "product" (default)
//! labels = ["A", "B"]               # optional, one per point
//! zeta = [0.014, 0.0075]            # a list …
//! director_deg = { from = 10.0, to = 30.0, count = 2 }   # … or an inclusive range
//! ```
//!
//! Axes are named by their bare manifest key; each key lives in exactly one
//! section ([`SWEEPABLE`]).

use crate::ManifestError;
use std::path::Path;

/// Whether a swept key holds an integer or a float in its section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueKind {
    Int,
    Float,
}

/// Every sweepable key: `(name, section, kind)`.
pub const SWEEPABLE: &[(&str, &str, ValueKind)] = &[
    ("E", "model", ValueKind::Float),
    ("nu", "model", ValueKind::Float),
    ("h", "model", ValueKind::Float),
    ("R", "model", ValueKind::Float),
    ("L", "model", ValueKind::Float),
    ("A", "model", ValueKind::Float),
    ("eta", "model", ValueKind::Float),
    ("gamma", "model", ValueKind::Float),
    ("Gamma", "model", ValueKind::Float),
    ("zeta", "model", ValueKind::Float),
    ("lambda", "model", ValueKind::Float),
    ("pressure", "model", ValueKind::Float),
    ("nz", "grid", ValueKind::Int),
    ("ns", "grid", ValueKind::Int),
    ("lz", "grid", ValueKind::Float),
    ("dt", "time", ValueKind::Float),
    ("t_end", "time", ValueKind::Float),
    ("save_every", "time", ValueKind::Float),
    ("series_every", "time", ValueKind::Float),
    ("director_deg", "initial", ValueKind::Float),
    ("q0", "initial", ValueKind::Float),
    // The seeds of `initial.noise` and `initial.disorder`, whichever are
    // given: one axis makes an ensemble of realisations.
    ("seed", "initial", ValueKind::Int),
    ("h_prime", "linear", ValueKind::Float),
];

/// The most points one manifest may expand to.
pub(crate) const MAX_POINTS: usize = 10_000;

/// The tables under `[initial]` whose `seed` a `seed` axis sets.
const SEEDED: [&str; 2] = ["noise", "disorder"];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepMode {
    /// Every combination of the axes, first axis slowest.
    Product,
    /// The i-th value of every axis together; axes must have equal lengths.
    Zip,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub key: &'static str,
    pub section: &'static str,
    pub kind: ValueKind,
    pub values: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub mode: SweepMode,
    pub labels: Option<Vec<String>>,
    pub axes: Vec<Axis>,
}

/// One expanded point: the label (if any) and `(axis, value)` pairs.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub label: Option<String>,
    pub values: Vec<(&'static str, &'static str, ValueKind, f64)>,
}

fn numbers(file: &Path, key: &str, v: &toml::Value) -> Result<Vec<f64>, ManifestError> {
    let bad = |msg: String| ManifestError::invalid(file, format!("sweep.{key}"), msg);
    match v {
        toml::Value::Array(items) => {
            if items.is_empty() {
                return Err(bad("expected a non-empty list of numbers, got []".into()));
            }
            items
                .iter()
                .map(|x| match x {
                    toml::Value::Float(f) => Ok(*f),
                    toml::Value::Integer(i) => Ok(*i as f64),
                    other => Err(bad(format!("expected numbers, got {}", other.type_str()))),
                })
                .collect()
        }
        toml::Value::Table(t) => {
            for k in t.keys() {
                if !["from", "to", "count"].contains(&k.as_str()) {
                    return Err(bad(format!(
                        "unknown key `{k}` in a range; expected `from`, `to`, `count`"
                    )));
                }
            }
            let num = |name: &str| -> Result<f64, ManifestError> {
                match t.get(name) {
                    Some(toml::Value::Float(f)) => Ok(*f),
                    Some(toml::Value::Integer(i)) => Ok(*i as f64),
                    Some(other) => Err(bad(format!("`{name}` must be a number, got {}", other.type_str()))),
                    None => Err(bad(format!(
                        "a range needs `from`, `to` and `count`; `{name}` is missing"
                    ))),
                }
            };
            let (from, to) = (num("from")?, num("to")?);
            let count = match t.get("count") {
                Some(toml::Value::Integer(c)) if *c >= 1 => *c as usize,
                Some(toml::Value::Integer(c)) => {
                    return Err(bad(format!("`count` must be a positive integer, got {c}")))
                }
                Some(other) => {
                    return Err(bad(format!(
                        "`count` must be a positive integer, got {}",
                        other.type_str()
                    )))
                }
                None => return Err(bad("a range needs `from`, `to` and `count`; `count` is missing".into())),
            };
            if count > MAX_POINTS {
                return Err(bad(format!(
                    "`count` = {count}; at most {MAX_POINTS} points are allowed in one manifest"
                )));
            }
            if count == 1 {
                return Ok(vec![from]);
            }
            Ok((0..count)
                .map(|i| from + (to - from) * i as f64 / (count - 1) as f64)
                .collect())
        }
        other => Err(bad(format!(
            "expected a list of numbers or {{ from, to, count }}, got {}",
            other.type_str()
        ))),
    }
}

/// Parses a `[sweep]` table.
pub fn parse(file: &Path, table: &toml::Table) -> Result<Sweep, ManifestError> {
    let mut mode = SweepMode::Product;
    let mut labels = None;
    let mut axes = Vec::new();
    for (key, value) in table {
        match key.as_str() {
            "mode" => {
                mode = match value.as_str() {
                    Some("product") => SweepMode::Product,
                    Some("zip") => SweepMode::Zip,
                    _ => {
                        return Err(ManifestError::invalid(
                            file,
                            "sweep.mode",
                            format!("expected \"product\" or \"zip\", got {value}"),
                        ))
                    }
                }
            }
            "labels" => {
                let list = value.as_array().and_then(|a| {
                    a.iter()
                        .map(|x| x.as_str().map(String::from))
                        .collect::<Option<Vec<_>>>()
                });
                labels = Some(
                    list.ok_or_else(|| ManifestError::invalid(file, "sweep.labels", "expected a list of strings"))?,
                );
            }
            _ => {
                let &(name, section, kind) = SWEEPABLE.iter().find(|(n, _, _)| n == key).ok_or_else(|| {
                    let names: Vec<&str> = SWEEPABLE.iter().map(|s| s.0).collect();
                    ManifestError::invalid(
                        file,
                        format!("sweep.{key}"),
                        format!(
                            "not a sweepable parameter; expected `mode`, `labels` or one of {}",
                            names.join(", ")
                        ),
                    )
                })?;
                let values = numbers(file, key, value)?;
                if kind == ValueKind::Int {
                    if let Some(v) = values.iter().find(|v| v.fract() != 0.0) {
                        return Err(ManifestError::invalid(
                            file,
                            format!("sweep.{key}"),
                            format!("`{key}` is an integer, got {v}"),
                        ));
                    }
                }
                axes.push(Axis {
                    key: name,
                    section,
                    kind,
                    values,
                });
            }
        }
    }
    if axes.is_empty() {
        return Err(ManifestError::invalid(
            file,
            "sweep",
            "a sweep needs at least one parameter axis",
        ));
    }
    let sweep = Sweep { mode, labels, axes };
    // Every point is resolved and hashed up front: bound the count (issue
    // 11, item 6), as a product of long axes can be astronomically large.
    let count = match sweep.mode {
        SweepMode::Zip => sweep.axes[0].values.len() as u128,
        SweepMode::Product => sweep.axes.iter().map(|a| a.values.len() as u128).product(),
    };
    if count > MAX_POINTS as u128 {
        return Err(ManifestError::invalid(
            file,
            "sweep",
            format!("{count} points; at most {MAX_POINTS} are allowed in one manifest (split the sweep)"),
        ));
    }
    if mode == SweepMode::Zip {
        let n = sweep.axes[0].values.len();
        if let Some(a) = sweep.axes.iter().find(|a| a.values.len() != n) {
            return Err(ManifestError::invalid(
                file,
                format!("sweep.{}", a.key),
                format!(
                    "zip sweeps need axes of equal length: `{}` has {}, `{}` has {n}",
                    a.key,
                    a.values.len(),
                    sweep.axes[0].key
                ),
            ));
        }
    }
    if let Some(l) = &sweep.labels {
        if l.len() != sweep.len() {
            return Err(ManifestError::invalid(
                file,
                "sweep.labels",
                format!("expected {} labels (one per point), got {}", sweep.len(), l.len()),
            ));
        }
    }
    Ok(sweep)
}

impl Sweep {
    pub fn len(&self) -> usize {
        match self.mode {
            SweepMode::Zip => self.axes[0].values.len(),
            SweepMode::Product => self.axes.iter().map(|a| a.values.len()).product(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn points(&self) -> Vec<SweepPoint> {
        (0..self.len())
            .map(|i| {
                let values = match self.mode {
                    SweepMode::Zip => self
                        .axes
                        .iter()
                        .map(|a| (a.key, a.section, a.kind, a.values[i]))
                        .collect(),
                    SweepMode::Product => {
                        let mut rest = i;
                        let mut out = Vec::with_capacity(self.axes.len());
                        for a in self.axes.iter().rev() {
                            out.push((a.key, a.section, a.kind, a.values[rest % a.values.len()]));
                            rest /= a.values.len();
                        }
                        out.reverse();
                        out
                    }
                };
                SweepPoint {
                    label: self.labels.as_ref().map(|l| l[i].clone()),
                    values,
                }
            })
            .collect()
    }
}

/// Writes a point's values into a manifest table, creating sections as
/// needed. A `seed` goes to every seeded table of `[initial]` and is an
/// error when there is none.
pub fn apply(file: &Path, table: &mut toml::Table, point: &SweepPoint) -> Result<(), ManifestError> {
    for &(key, section, kind, value) in &point.values {
        let sec = table
            .entry(section)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        let toml::Value::Table(t) = sec else {
            return Err(ManifestError::invalid(file, section, "expected a table"));
        };
        let v = match kind {
            ValueKind::Int => toml::Value::Integer(value as i64),
            ValueKind::Float => toml::Value::Float(value),
        };
        if key == "seed" {
            let mut seeded = 0;
            for name in SEEDED {
                if let Some(toml::Value::Table(inner)) = t.get_mut(name) {
                    inner.insert(key.to_string(), v.clone());
                    seeded += 1;
                }
            }
            if seeded == 0 {
                return Err(ManifestError::invalid(
                    file,
                    "sweep.seed",
                    "a seed axis needs initial.noise or initial.disorder to seed",
                ));
            }
        } else {
            t.insert(key.to_string(), v);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The model's one list of parameter names is what `[model]` accepts
    /// and what a sweep may vary (with `pressure`, which is not a scalar).
    #[test]
    fn model_keys_are_the_models_own_list() {
        let swept: Vec<&str> = SWEEPABLE.iter().filter(|s| s.1 == "model").map(|s| s.0).collect();
        let mut want = model::ModelParams::SCALAR_NAMES.to_vec();
        want.push("pressure");
        assert_eq!(swept, want);
        let table: String = model::ModelParams::SCALAR_NAMES
            .iter()
            .map(|k| format!("{k} = 0.1\n"))
            .collect();
        let parsed: Result<crate::manifest::ModelSection, _> = toml::from_str(&table);
        assert!(parsed.is_ok(), "{parsed:?}");
    }

    fn sweep(src: &str) -> Result<Sweep, ManifestError> {
        parse(Path::new("m.toml"), &src.parse::<toml::Table>().unwrap())
    }

    #[test]
    fn product_is_row_major_and_ranges_are_inclusive() {
        let s = sweep("zeta = [1, 2]\ndirector_deg = { from = 0.0, to = 90.0, count = 3 }").unwrap();
        let pts = s.points();
        assert_eq!(pts.len(), 6);
        let flat: Vec<(f64, f64)> = pts.iter().map(|p| (p.values[0].3, p.values[1].3)).collect();
        assert_eq!(
            flat,
            vec![
                (1.0, 0.0),
                (1.0, 45.0),
                (1.0, 90.0),
                (2.0, 0.0),
                (2.0, 45.0),
                (2.0, 90.0)
            ]
        );
    }

    #[test]
    fn zip_pairs_values_and_labels() {
        let s = sweep("mode = \"zip\"\nlabels = [\"A\", \"B\"]\nzeta = [1, 2]\ndirector_deg = [10, 20]").unwrap();
        let p = s.points();
        assert_eq!(p[1].label.as_deref(), Some("B"));
        assert_eq!((p[1].values[0].3, p[1].values[1].3), (2.0, 20.0));
    }

    #[test]
    fn a_seed_axis_seeds_noise_and_disorder() {
        let s = sweep("seed = [5, 6]").unwrap();
        let mut t: toml::Table = "[initial]\nnoise = { fields = [\"w\"], amplitude = 1e-3, seed = 1 }\ndisorder = { amplitude = 0.1, seed = 1 }"
            .parse()
            .unwrap();
        apply(Path::new("m.toml"), &mut t, &s.points()[1]).unwrap();
        for name in SEEDED {
            assert_eq!(t["initial"][name]["seed"].as_integer(), Some(6), "{name}");
        }
        let mut bare: toml::Table = "[initial]\ndirector_deg = 90.0".parse().unwrap();
        let e = apply(Path::new("m.toml"), &mut bare, &s.points()[0]).unwrap_err();
        assert_eq!(e.key(), Some("sweep.seed"), "{e}");
    }

    #[test]
    fn bad_sweeps_name_the_key() {
        for (src, key) in [
            ("zeta = { from = 0, to = 1, count = 0 }", "sweep.zeta"),
            ("zeta = []", "sweep.zeta"),
            ("colour = [1]", "sweep.colour"),
            ("nz = [10.5]", "sweep.nz"),
            ("mode = \"zip\"\nzeta = [1, 2]\nlambda = [1]", "sweep.lambda"),
            ("labels = [\"A\"]\nzeta = [1, 2]", "sweep.labels"),
        ] {
            let e = sweep(src).unwrap_err();
            assert_eq!(e.key(), Some(key), "{src}: {e}");
        }
    }
}
