//! Compact copies of stored runs for the classifier's tests on real runs
//! (issue 10, item 3): exactly what [`crate::analyse::analyse`] reads — the
//! series, the point lines along `z` and `s`, the last two frames of `w`,
//! the last frame of `q1`, `q2` and the attributes the analysis needs —
//! with the series rows thinned to every `every`-th (the last row always
//! kept), lines and frames as `f32`, so a run of 150 000 time units fits in
//! about half a megabyte. The copy is itself a result file of the same
//! layout (the earlier frame of `q1`, `q2`, never read, is stored as zeros),
//! so the tests run the analysis the pipeline runs.

use crate::analyse::frame;
use anyhow::{ensure, Context, Result};
use std::path::Path;
use store::{BuildInfo, PendingResult, Provenance, ResultReader};

/// The series columns and lines the classifier reads.
const SERIES: [&str; 5] = ["time", "w_rms", "psi_mean", "phi_w", "uniformity"];
const LINES: [&str; 6] = ["q1_s0", "q2_s0", "w_s0", "q1_z0", "q2_z0", "w_z0"];
const ATTRS_F64: [&str; 4] = ["nz", "ns", "lz", "model_R"];

/// Rows `0, every, 2·every, …` and the last.
fn kept_rows(n: usize, every: usize) -> Vec<usize> {
    let mut rows: Vec<usize> = (0..n).step_by(every.max(1)).collect();
    if rows.last() != Some(&(n - 1)) {
        rows.push(n - 1);
    }
    rows
}

pub fn export(source: &Path, out: &Path, every: usize, workspace: &Path) -> Result<()> {
    let res = ResultReader::open(source)?;
    ensure!(
        res.attr_str("kind")? == "simulation",
        "{}: not a simulation result",
        source.display()
    );
    let t = res.array_1d("series/time")?;
    let rows = kept_rows(t.len(), every);
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
    }
    let pending = PendingResult::standalone(out)?;
    let w = pending.writer();
    for c in SERIES {
        let v = res.array_1d(&format!("series/{c}"))?;
        w.array_1d(&format!("series/{c}"), &rows.iter().map(|&k| v[k]).collect::<Vec<_>>())?;
    }
    for l in LINES {
        let (shape, v) = res.array(&format!("lines/{l}"))?;
        let n = shape[1];
        let kept: Vec<f32> = rows
            .iter()
            .flat_map(|&k| &v[k * n..(k + 1) * n])
            .map(|&x| x as f32)
            .collect();
        w.array_nd(&format!("lines/{l}"), &[rows.len(), n], &kept)?;
    }
    let times = res.array_1d("time")?;
    let last: Vec<f64> = times[times.len().saturating_sub(2)..].to_vec();
    w.array_1d("time", &last)?;
    let (nz, ns) = (res.attr_f64("nz")? as usize, res.attr_f64("ns")? as usize);
    for f in ["w", "q1", "q2"] {
        let mut data: Vec<f32> = Vec::with_capacity(last.len() * nz * ns);
        for back in (1..=last.len() as isize).rev() {
            if f == "w" || back == 1 {
                data.extend(frame(&res, f, -back)?.iter().map(|&x| x as f32));
            } else {
                data.extend(std::iter::repeat_n(0.0f32, nz * ns));
            }
        }
        w.array_nd(&format!("fields/{f}"), &[last.len(), nz, ns], &data)?;
    }
    for a in ATTRS_F64 {
        w.attr_f64("/", a, res.attr_f64(a)?)?;
    }
    w.attr_f64("/", "fixture_series_every_row", every as f64)?;
    w.attr_str("/", "fixture_source", &res.attr_str("hash")?)?;
    pending.commit(&provenance_of(&res, workspace)?)?;
    Ok(())
}

/// The provenance of a file derived from the result `res` (a fixture, a
/// view): the source's, with this build and the time of writing.
pub fn provenance_of(res: &ResultReader, workspace: &Path) -> Result<Provenance> {
    Ok(Provenance {
        hash: res.attr_str("hash")?,
        kind: res.attr_str("kind")?,
        numerics_version: res.attr_f64("numerics_version")? as u32,
        resolved_spec: res.attr_str("resolved_spec")?,
        experiment_id: res.attr_str("experiment_id")?,
        profile: res.attr_str("profile")?,
        manifest_path: res.attr_str("manifest_path")?,
        manifest_text: res.attr_str("manifest_text")?,
        threads: res.attr_f64("threads")? as usize,
        wall_time_s: res.attr_f64("wall_time_s")?,
        created_utc: store::provenance::now_utc(),
        build: BuildInfo::collect(workspace),
    })
}

#[cfg(test)]
mod tests {
    use super::kept_rows;

    #[test]
    fn the_last_row_is_always_kept() {
        assert_eq!(kept_rows(10, 4), vec![0, 4, 8, 9]);
        assert_eq!(kept_rows(9, 4), vec![0, 4, 8]);
        assert_eq!(kept_rows(3, 1), vec![0, 1, 2]);
    }
}
