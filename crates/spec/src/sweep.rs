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

use crate::manifest::{Manifest, PressureValue};
use crate::ManifestError;
use std::path::Path;

/// Whether a swept key holds an integer or a float in its section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ValueKind {
    Int,
    Float,
}

/// A key a sweep may vary: its bare name, the section it lives in, whether
/// it is an integer, and how an axis value is written into a parsed
/// manifest (typed: no TOML table is edited or converted per point).
pub struct Sweepable {
    pub name: &'static str,
    pub section: &'static str,
    pub kind: ValueKind,
    set: fn(&mut Manifest, f64) -> Result<(), &'static str>,
}

impl std::fmt::Debug for Sweepable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}.{}", self.section, self.name)
    }
}

impl PartialEq for Sweepable {
    fn eq(&self, other: &Self) -> bool {
        (self.name, self.section) == (other.name, other.section)
    }
}

macro_rules! float {
    ($name:literal, $section:ident . $field:ident) => {
        Sweepable {
            name: $name,
            section: stringify!($section),
            kind: ValueKind::Float,
            set: |m, v| {
                m.$section.$field = Some(v);
                Ok(())
            },
        }
    };
}

macro_rules! int {
    ($name:literal, $section:ident . $field:ident) => {
        Sweepable {
            name: $name,
            section: stringify!($section),
            kind: ValueKind::Int,
            set: |m, v| {
                m.$section.$field = Some(v as i64);
                Ok(())
            },
        }
    };
}

/// Every sweepable key.
pub const SWEEPABLE: &[Sweepable] = &[
    float!("E", model.E),
    float!("nu", model.nu),
    float!("h", model.h),
    float!("R", model.R),
    float!("L", model.L),
    float!("A", model.A),
    float!("eta", model.eta),
    float!("gamma", model.gamma),
    float!("Gamma", model.Gamma),
    float!("zeta", model.zeta),
    float!("lambda", model.lambda),
    Sweepable {
        name: "pressure",
        section: "model",
        kind: ValueKind::Float,
        set: |m, v| {
            m.model.pressure = Some(PressureValue::Number(v));
            Ok(())
        },
    },
    int!("nz", grid.nz),
    int!("ns", grid.ns),
    float!("lz", grid.lz),
    float!("dt", time.dt),
    float!("t_end", time.t_end),
    float!("save_every", time.save_every),
    float!("series_every", time.series_every),
    float!("director_deg", initial.director_deg),
    float!("q0", initial.q0),
    // The seeds of `initial.noise` and `initial.disorder`, whichever are
    // given: one axis makes an ensemble of realisations.
    Sweepable {
        name: "seed",
        section: "initial",
        kind: ValueKind::Int,
        set: |m, v| {
            let i = &mut m.initial;
            if i.noise.is_none() && i.disorder.is_none() {
                return Err("a seed axis needs initial.noise or initial.disorder to seed");
            }
            if let Some(n) = &mut i.noise {
                n.seed = v as u64;
            }
            if let Some(d) = &mut i.disorder {
                d.seed = v as u64;
            }
            Ok(())
        },
    },
    Sweepable {
        name: "h_prime",
        section: "linear",
        kind: ValueKind::Float,
        set: |m, v| match &mut m.linear {
            Some(l) => {
                l.h_prime = Some(v);
                Ok(())
            }
            None => Err("a linear-theory parameter; this manifest has no [linear] section"),
        },
    },
];

/// The most points one manifest may expand to.
pub(crate) const MAX_POINTS: usize = 10_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepMode {
    /// Every combination of the axes, first axis slowest.
    Product,
    /// The i-th value of every axis together; axes must have equal lengths.
    Zip,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub param: &'static Sweepable,
    pub values: Vec<f64>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Sweep {
    pub mode: SweepMode,
    pub labels: Option<Vec<String>>,
    pub axes: Vec<Axis>,
}

/// One expanded point: the label (if any) and `(parameter, value)` pairs.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub label: Option<String>,
    pub values: Vec<(&'static Sweepable, f64)>,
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
            _ => axes.push(axis(file, key, value)?),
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
    // Every point is resolved and hashed up front: bound the count, as a
    // product of long axes can be astronomically large.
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
                format!("sweep.{}", a.param.name),
                format!(
                    "zip sweeps need axes of equal length: `{}` has {}, `{}` has {n}",
                    a.param.name,
                    a.values.len(),
                    sweep.axes[0].param.name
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

/// One `sweep.<parameter> = [values]` axis: a sweepable parameter (a close
/// name suggested for a typo), its values numbers, integers where the
/// parameter is one, and seeds non-negative.
fn axis(file: &Path, key: &str, value: &toml::Value) -> Result<Axis, ManifestError> {
    let param = SWEEPABLE.iter().find(|s| s.name == key).ok_or_else(|| {
        let names: Vec<&str> = SWEEPABLE.iter().map(|s| s.name).collect();
        ManifestError::invalid(
            file,
            format!("sweep.{key}"),
            format!(
                "not a sweepable parameter; expected `mode`, `labels` or one of {}{}",
                names.join(", "),
                crate::suggest::did_you_mean(key, &names)
            ),
        )
    })?;
    let values = numbers(file, key, value)?;
    if param.kind == ValueKind::Int {
        if let Some(v) = values.iter().find(|v| v.fract() != 0.0) {
            return Err(ManifestError::invalid(
                file,
                format!("sweep.{key}"),
                format!("`{key}` is an integer, got {v}"),
            ));
        }
        // A seed is unsigned; other integers are checked by validation.
        if let Some(v) = values.iter().find(|v| param.name == "seed" && **v < 0.0) {
            return Err(ManifestError::invalid(
                file,
                format!("sweep.{key}"),
                format!("a seed is a non-negative integer, got {v}"),
            ));
        }
    }
    Ok(Axis { param, values })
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
                    SweepMode::Zip => self.axes.iter().map(|a| (a.param, a.values[i])).collect(),
                    SweepMode::Product => {
                        let mut rest = i;
                        let mut out = Vec::with_capacity(self.axes.len());
                        for a in self.axes.iter().rev() {
                            out.push((a.param, a.values[rest % a.values.len()]));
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

/// Writes a point's values into a parsed manifest. A `seed` goes to every
/// seeded table of `[initial]` and is an error when there is none.
pub fn apply(file: &Path, m: &mut Manifest, point: &SweepPoint) -> Result<(), ManifestError> {
    for &(param, value) in &point.values {
        (param.set)(m, value).map_err(|why| ManifestError::invalid(file, format!("sweep.{}", param.name), why))?;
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
        let swept: Vec<&str> = SWEEPABLE
            .iter()
            .filter(|s| s.section == "model")
            .map(|s| s.name)
            .collect();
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
        let flat: Vec<(f64, f64)> = pts.iter().map(|p| (p.values[0].1, p.values[1].1)).collect();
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
        assert_eq!((p[1].values[0].1, p[1].values[1].1), (2.0, 20.0));
    }

    #[test]
    fn a_seed_axis_seeds_noise_and_disorder() {
        let s = sweep("seed = [5, 6]").unwrap();
        let mut m = manifest(
            "[initial]\nnoise = { fields = [\"w\"], amplitude = 1e-3, seed = 1 }\ndisorder = { amplitude = 0.1, seed = 1 }",
        );
        apply(Path::new("m.toml"), &mut m, &s.points()[1]).unwrap();
        assert_eq!(m.initial.noise.map(|n| n.seed), Some(6));
        assert_eq!(m.initial.disorder.map(|d| d.seed), Some(6));
        let mut bare = manifest("[initial]\ndirector_deg = 90.0");
        let e = apply(Path::new("m.toml"), &mut bare, &s.points()[0]).unwrap_err();
        assert_eq!(e.key(), Some("sweep.seed"), "{e}");
    }

    fn manifest(body: &str) -> Manifest {
        toml::from_str(&format!("[experiment]\nid = \"t\"\n{body}")).unwrap()
    }

    /// Every axis writes the key it names: the value read back from the
    /// typed manifest by its section and name (through TOML, as a user
    /// would have written it) is the axis value.
    #[test]
    fn every_axis_sets_its_own_key() {
        for p in SWEEPABLE {
            let mut m = manifest("[initial]\ndisorder = { amplitude = 0.1, seed = 1 }\n[linear]\ntask = \"mode\"");
            let point = SweepPoint {
                label: None,
                values: vec![(p, 7.0)],
            };
            apply(Path::new("m.toml"), &mut m, &point).unwrap();
            let v = match (p.section, p.name) {
                ("model", "pressure") => match m.model.pressure {
                    Some(PressureValue::Number(x)) => Some(x),
                    _ => None,
                },
                ("model", name) => model_scalar(&m.model, name),
                ("grid", "nz") => m.grid.nz.map(|x| x as f64),
                ("grid", "ns") => m.grid.ns.map(|x| x as f64),
                ("grid", "lz") => m.grid.lz,
                ("time", "dt") => m.time.dt,
                ("time", "t_end") => m.time.t_end,
                ("time", "save_every") => m.time.save_every,
                ("time", "series_every") => m.time.series_every,
                ("initial", "director_deg") => m.initial.director_deg,
                ("initial", "q0") => m.initial.q0,
                ("initial", "seed") => m.initial.disorder.map(|d| d.seed as f64),
                ("linear", "h_prime") => m.linear.and_then(|l| l.h_prime),
                other => panic!("no check for {other:?}"),
            };
            assert_eq!(v, Some(7.0), "{p:?}");
        }
    }

    /// A model scalar by its manifest name: a list written apart from the
    /// setters, so a setter writing the wrong field is caught.
    fn model_scalar(m: &crate::manifest::ModelSection, name: &str) -> Option<f64> {
        let fields = [
            ("E", m.E),
            ("nu", m.nu),
            ("h", m.h),
            ("R", m.R),
            ("L", m.L),
            ("A", m.A),
            ("eta", m.eta),
            ("gamma", m.gamma),
            ("Gamma", m.Gamma),
            ("zeta", m.zeta),
            ("lambda", m.lambda),
        ];
        fields.iter().find(|(n, _)| *n == name).and_then(|(_, v)| *v)
    }

    #[test]
    fn a_linear_axis_on_a_simulation_is_an_error() {
        let s = sweep("h_prime = [1e-5]").unwrap();
        let mut m = manifest("[model]\nzeta = -0.04");
        let e = apply(Path::new("m.toml"), &mut m, &s.points()[0]).unwrap_err();
        assert_eq!(e.key(), Some("sweep.h_prime"), "{e}");
        assert!(m.linear.is_none(), "a simulation must not turn into a linear task");
    }

    #[test]
    fn bad_sweeps_name_the_key() {
        for (src, key) in [
            ("zeta = { from = 0, to = 1, count = 0 }", "sweep.zeta"),
            ("zeta = []", "sweep.zeta"),
            ("colour = [1]", "sweep.colour"),
            ("nz = [10.5]", "sweep.nz"),
            ("seed = [-1]", "sweep.seed"),
            ("mode = \"zip\"\nzeta = [1, 2]\nlambda = [1]", "sweep.lambda"),
            ("labels = [\"A\"]\nzeta = [1, 2]", "sweep.labels"),
        ] {
            let e = sweep(src).unwrap_err();
            assert_eq!(e.key(), Some(key), "{src}: {e}");
        }
    }
}
