//! Compact copies of stored runs for the classifier's tests on real runs:
//! exactly what [`crate::analyse::analyse`] reads — the
//! series, the point lines along `z` and `s`, the last two frames of `w`,
//! the last frame of `q1`, `q2` and the attributes the analysis needs —
//! with the series rows thinned to every `every`-th (the last row always
//! kept), lines and frames as `f32`, so a run of 150 000 time units fits in
//! about half a megabyte. The copy is itself a result file of the same
//! layout (the earlier frame of `q1`, `q2`, never read, is stored as zeros),
//! so the tests run the analysis the pipeline runs.

use anyhow::{ensure, Context, Result};
use model::series::Columns;
use model::Field;
use results::simulation::{Run, Writer};
use std::path::Path;
use store::{BuildInfo, PendingResult, Provenance, ResultReader};

/// The lines the classifier reads.
const LINES: [&str; 6] = ["q1_s0", "q2_s0", "w_s0", "q1_z0", "q2_z0", "w_z0"];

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
        res.attr_str("kind")? == results::simulation::KIND,
        "{}: not a simulation result",
        source.display()
    );
    let run = Run::open(&res)?;
    let series = run.series()?;
    let total_rows = series.len();
    let rows = kept_rows(total_rows, every);
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
    }
    let pending = PendingResult::standalone(out)?;
    let w = pending.writer();
    let fx = Writer::new(&w, &run.attrs)?;
    let thinned = Columns::from_array(series.into_array().map(|c| rows.iter().map(|&k| c[k]).collect()));
    fx.series(&thinned)?;
    for l in LINES {
        let v = run.line(l)?;
        let n = v.len() / total_rows;
        let kept: Vec<f32> = rows
            .iter()
            .flat_map(|&k| &v[k * n..(k + 1) * n])
            .map(|&x| x as f32)
            .collect();
        fx.line(l, rows.len(), &kept)?;
    }
    // The director's modes, thinned like the series (results of formats
    // 1–3 have none; their fixtures then have none either).
    if let Some(d) = run.director_modes()? {
        let per_row = d.m.len() * d.n.len();
        let coefficients: Vec<(f64, f64)> = rows
            .iter()
            .flat_map(|&k| &d.coefficients[k * per_row..(k + 1) * per_row])
            .copied()
            .collect();
        let power: Vec<f64> = rows.iter().map(|&k| d.power[k]).collect();
        fx.modes(&coefficients, &power)?;
    }
    let times = run.times();
    let last: Vec<f64> = times[times.len().saturating_sub(2)..].to_vec();
    fx.times(&last)?;
    let cells = run.grid().len();
    for f in [Field::W, Field::Q1, Field::Q2] {
        let mut data: Vec<f32> = Vec::with_capacity(last.len() * cells);
        for back in (1..=last.len() as isize).rev() {
            if f == Field::W || back == 1 {
                data.extend(run.frame(f, -back)?.iter().map(|&x| x as f32));
            } else {
                data.extend(std::iter::repeat_n(0.0f32, cells));
            }
        }
        fx.field_whole(f, last.len(), &data)?;
    }
    fx.outcome(&run.outcome()?)?;
    w.attr_u64("/", "fixture_series_every_row", every as u64)?;
    w.attr_str("/", "fixture_source", &res.attr_str("hash")?)?;
    pending.commit(&provenance_of(&res, workspace)?)?;
    Ok(())
}

/// The provenance of a file derived from the result `res` (a fixture, a
/// view): the source's, with this build and the time of writing.
pub(crate) fn provenance_of(res: &ResultReader, workspace: &Path) -> Result<Provenance> {
    Ok(Provenance {
        created_utc: store::provenance::now_utc(),
        build: BuildInfo::collect(workspace),
        ..Provenance::read(res)?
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
