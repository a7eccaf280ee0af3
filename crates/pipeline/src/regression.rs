//! Regression data (`tests/regression/<id>.json`): summary observables with
//! per-quantity tolerances `|a − e| ≤ atol + rtol·|e|`, and the header saying
//! where the expected numbers came from.

use crate::observables::Observable;
use anyhow::{Context as _, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Header {
    pub blessed_utc: String,
    pub git_commit: String,
    /// Uncommitted changes when blessed; `null` outside a checkout. Files
    /// blessed before `git_dirty` became a flag say `"true"`/`"false"`/`"unknown"`.
    #[serde(deserialize_with = "flag_or_legacy_string")]
    pub git_dirty: Option<bool>,
    pub crate_version: String,
    pub rustc_version: String,
    pub host: String,
    pub result_hashes: Vec<String>,
}

fn flag_or_legacy_string<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<bool>, D::Error> {
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Flag {
        Bool(Option<bool>),
        Text(String),
    }
    Ok(match Flag::deserialize(d)? {
        Flag::Bool(b) => b,
        Flag::Text(t) => match t.as_str() {
            "true" => Some(true),
            "false" => Some(false),
            _ => None,
        },
    })
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Quantity {
    pub name: String,
    pub expected: f64,
    pub atol: f64,
    pub rtol: f64,
}

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RegressionFile {
    pub experiment: String,
    pub profile: String,
    pub header: Header,
    pub quantities: Vec<Quantity>,
}

impl RegressionFile {
    pub fn read(path: &Path) -> Result<RegressionFile> {
        // Regression data is a page of JSON per experiment.
        let text = durable::read_text_capped(path, 16 << 20).with_context(|| {
            format!(
                "{}: cannot read regression data (create it with `cargo xtask bless <id>`)",
                path.display()
            )
        })?;
        serde_json::from_str(&text).with_context(|| format!("{}: not valid regression data", path.display()))
    }

    /// Writes atomically, keeping the tolerances of quantities already present
    /// in `previous` (they may have been tuned by hand).
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self)? + "\n";
        durable::write(path, text.as_bytes())?;
        Ok(())
    }
}

/// New regression data from observables, tolerances from `previous` where known.
pub fn bless(
    experiment: &str,
    profile: &str,
    header: Header,
    obs: &[Observable],
    previous: Option<&RegressionFile>,
) -> RegressionFile {
    let quantities = obs
        .iter()
        .map(|o| {
            let prev = previous.and_then(|p| p.quantities.iter().find(|q| q.name == o.name));
            Quantity {
                name: o.name.clone(),
                expected: o.value,
                atol: prev.map_or(o.atol, |p| p.atol),
                rtol: prev.map_or(o.rtol, |p| p.rtol),
            }
        })
        .collect();
    RegressionFile {
        experiment: experiment.into(),
        profile: profile.into(),
        header,
        quantities,
    }
}

/// One row of a check.
#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub name: String,
    pub expected: f64,
    pub actual: Option<f64>,
    pub abs_err: f64,
    pub rel_err: f64,
    pub tolerance: f64,
    pub pass: bool,
}

/// Compares observables with expectations. A quantity missing on either side
/// fails: a silently dropped observable is a regression too.
pub fn check(expected: &RegressionFile, actual: &[Observable]) -> Vec<Row> {
    let mut rows: Vec<Row> = expected
        .quantities
        .iter()
        .map(|q| {
            let a = actual.iter().find(|o| o.name == q.name).map(|o| o.value);
            let tol = q.atol + q.rtol * q.expected.abs();
            let (abs_err, rel_err, pass) = match a {
                Some(v) => {
                    let d = (v - q.expected).abs();
                    (d, if q.expected != 0.0 { d / q.expected.abs() } else { d }, d <= tol)
                }
                None => (f64::NAN, f64::NAN, false),
            };
            Row {
                name: q.name.clone(),
                expected: q.expected,
                actual: a,
                abs_err,
                rel_err,
                tolerance: tol,
                pass,
            }
        })
        .collect();
    for o in actual {
        if !expected.quantities.iter().any(|q| q.name == o.name) {
            rows.push(Row {
                name: o.name.clone(),
                expected: f64::NAN,
                actual: Some(o.value),
                abs_err: f64::NAN,
                rel_err: f64::NAN,
                tolerance: f64::NAN,
                pass: false,
            });
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(q: Vec<Quantity>) -> RegressionFile {
        let header = Header {
            blessed_utc: String::new(),
            git_commit: String::new(),
            git_dirty: None,
            crate_version: String::new(),
            rustc_version: String::new(),
            host: String::new(),
            result_hashes: vec![],
        };
        RegressionFile {
            experiment: "x".into(),
            profile: "quick".into(),
            header,
            quantities: q,
        }
    }

    /// serde_json's default float parser may be one ulp off; with
    /// `float_roundtrip` a blessed value reads back bit for bit, so an
    /// exact quantity can be checked exactly.
    #[test]
    fn blessed_values_read_back_bit_exact() {
        let values = [
            0.9333457104230195,
            2.491775754e-3 + 1e-19,
            1.0 / 3.0,
            -2.416797062e4,
            5e-324,
            f64::MAX,
        ];
        let f = file(
            values
                .iter()
                .enumerate()
                .map(|(k, &v)| Quantity {
                    name: format!("q{k}"),
                    expected: v,
                    atol: 0.0,
                    rtol: 0.0,
                })
                .collect(),
        );
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.json");
        f.write(&p).unwrap();
        let back = RegressionFile::read(&p).unwrap();
        for (q, v) in back.quantities.iter().zip(values) {
            assert_eq!(q.expected.to_bits(), v.to_bits(), "{}", q.name);
        }
    }

    #[test]
    fn tolerance_is_atol_plus_rtol_and_missing_quantities_fail() {
        let f = file(vec![
            Quantity {
                name: "a".into(),
                expected: 2.0,
                atol: 0.1,
                rtol: 0.05,
            },
            Quantity {
                name: "b".into(),
                expected: 1.0,
                atol: 0.0,
                rtol: 0.0,
            },
        ]);
        let obs = |a: f64| {
            vec![
                Observable {
                    name: "a".into(),
                    value: a,
                    atol: 0.0,
                    rtol: 0.0,
                },
                Observable {
                    name: "b".into(),
                    value: 1.0,
                    atol: 0.0,
                    rtol: 0.0,
                },
            ]
        };
        assert!(check(&f, &obs(2.19)).iter().all(|r| r.pass)); // 0.19 ≤ 0.1 + 0.05·2
        assert!(!check(&f, &obs(2.21))[0].pass);
        let only_a = vec![Observable {
            name: "a".into(),
            value: 2.0,
            atol: 0.0,
            rtol: 0.0,
        }];
        assert!(!check(&f, &only_a)[1].pass);
        let extra = [
            obs(2.0),
            vec![Observable {
                name: "c".into(),
                value: 0.0,
                atol: 0.0,
                rtol: 0.0,
            }],
        ]
        .concat();
        assert!(!check(&f, &extra).last().unwrap().pass);
    }
}
