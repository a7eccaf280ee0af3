//! A simulation point: the solver runs in its work directory
//! (`runs/.<hash>.work`, resumable), then the run file is assembled under a
//! temporary name and renamed into place, with an XDMF sidecar for ParaView.
//! A blow-up leaves `runs/<hash>.failed.h5` holding the last good state and
//! the error, and is never a cache hit. Layout: README, "Run files".

use crate::context::Context;
use crate::pipeline::{provenance, Resolved};
use anyhow::{Context as _, Result};
use indicatif::{ProgressBar, ProgressStyle};
use model::diagnostics::{line_offsets, LINES};
use model::{Field, Fields};
use solver::checkpoint::{WorkDir, SERIES_COLUMNS};
use solver::run::{Finished, RunError};
use solver::{Control, Progress, SimSpec};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;
use store::{ResultWriter, Store};

/// Step, simulated time, steps/s and time left, on a terminal only.
struct Bar {
    pb: ProgressBar,
    label: String,
    quiet: bool,
}

impl Bar {
    fn new(label: &str, quiet: bool) -> Bar {
        let bar = |pb| Bar {
            pb,
            label: label.to_string(),
            quiet,
        };
        if quiet || !std::io::stderr().is_terminal() {
            return bar(ProgressBar::hidden());
        }
        let pb = ProgressBar::new(1);
        pb.set_style(
            ProgressStyle::with_template("{prefix} [{bar:28}] step {pos}/{len} {msg} {per_sec} eta {eta}")
                .expect("static template")
                .progress_chars("=> "),
        );
        pb.set_prefix(label.to_string());
        bar(pb)
    }
}

impl Progress for Bar {
    fn started(&self, step: u64, n_steps: u64) {
        self.pb.set_length(n_steps);
        self.pb.set_position(step);
        self.pb.reset_eta();
    }
    fn advanced(&self, step: u64, time: f64) {
        self.pb.set_position(step);
        self.pb.set_message(format!("t = {time:.1}"));
    }
    fn note(&self, message: &str) {
        if self.quiet {
            return;
        }
        let line = format!("{}: {message}", self.label);
        if self.pb.is_hidden() {
            eprintln!("{line}");
        } else {
            self.pb.println(line);
        }
    }
}

fn write_common(w: &ResultWriter, sim: &SimSpec) -> Result<()> {
    let g = sim.grid;
    w.array_1d("grid/z", &g.z())?;
    w.array_1d("grid/s", &g.s())?;
    let t = &sim.time;
    w.attr_str("/", "scheme", &t.scheme)?;
    for (k, v) in [
        ("dt", t.dt),
        ("t_end", t.t_end),
        ("save_every", t.save_every),
        ("series_every", t.series_every),
        ("nz", g.nz as f64),
        ("ns", g.ns as f64),
        ("lz", g.lz),
        ("dz", g.dz()),
        ("ds", g.ds()),
    ] {
        w.attr_f64("/", k, v)?;
    }
    let m = &sim.model;
    for (k, v) in [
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
    ] {
        w.attr_f64("/", &format!("model_{k}"), v)?;
    }
    Ok(())
}

/// `/series/<column>` [n_rows] and `/lines/<line>` [n_rows, nz or ns]: the
/// kymograph lines along `z` and along `s` at the series times.
fn write_series(w: &ResultWriter, rows: &[solver::checkpoint::SeriesRow], grid: model::Grid) -> Result<()> {
    for (c, name) in SERIES_COLUMNS.iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r.scalars[c]).collect();
        w.array_1d(&format!("series/{name}"), &col)?;
    }
    for ((name, axis), at) in LINES.iter().zip(line_offsets(grid)) {
        let len = axis.len(grid);
        let data: Vec<f64> = rows.iter().flat_map(|r| &r.lines[at..at + len]).copied().collect();
        w.array_nd(&format!("lines/{name}"), &[rows.len(), len], &data)?;
    }
    Ok(())
}

fn write_fields(w: &ResultWriter, frames: &[(f64, Fields)]) -> Result<()> {
    let g = frames[0].1.grid;
    for f in Field::ALL {
        let fw = w.frames(&format!("fields/{}", f.name()), frames.len(), g.nz, g.ns)?;
        for (k, (_, fields)) in frames.iter().enumerate() {
            fw.write(k, fields.get(f))?;
        }
    }
    w.array_1d("time", &frames.iter().map(|(t, _)| *t).collect::<Vec<_>>())?;
    Ok(())
}

/// The run file from a finished work directory, frame by frame (one frame
/// in memory at a time).
fn write_run(w: &ResultWriter, sim: &SimSpec, work: &WorkDir, fin: &Finished) -> Result<()> {
    let g = sim.grid;
    let n = fin.frames as usize;
    let mut times = Vec::with_capacity(n);
    let writers: Vec<_> = Field::ALL
        .iter()
        .map(|f| w.frames(&format!("fields/{}", f.name()), n, g.nz, g.ns))
        .collect::<Result<_, _>>()?;
    for k in 0..n {
        let (t, fields) = work.read_frame(k as u64, g)?;
        for (fw, f) in writers.iter().zip(Field::ALL) {
            fw.write(k, fields.get(f))?;
        }
        times.push(t);
    }
    w.array_1d("time", &times)?;
    write_common(w, sim)?;
    write_series(w, &work.read_series(g)?, g)?;
    w.attr_f64("/", "steps", fin.steps as f64)?;
    w.attr_f64("/", "rejected_steps", fin.rejected as f64)?;
    w.attr_f64(
        "/",
        "rejected_fraction",
        fin.rejected as f64 / (fin.steps + fin.rejected).max(1) as f64,
    )?;
    w.attr_f64("/", "tolerance", sim.time.tolerance.unwrap_or(-1.0))?;
    w.attr_f64("/", "pressure", fin.pressure)?;
    w.attr_f64("/", "resumed_from_step", fin.resumed_from.map_or(-1.0, |s| s as f64))?;
    Ok(())
}

pub fn simulate(
    ctx: &Context,
    store: &Store,
    r: &Resolved,
    i: usize,
    sim: &SimSpec,
    checkpoint_every_steps: Option<u64>,
) -> Result<PathBuf> {
    let hash = &r.hashes[i];
    let t0 = Instant::now();
    let work_path = store.work_dir(hash);
    let work = WorkDir::open(&work_path)?;
    let bar = Bar::new(&r.label(i), ctx.quiet);
    let control = Control {
        checkpoint_every_steps,
        run_key: hash.clone(),
        interrupt: Some(&crate::signals::RECEIVED),
    };
    let outcome = solver::run(sim, &work, &control, &bar);
    bar.pb.finish_and_clear();
    match outcome {
        Ok(fin) => {
            if let Some(s) = fin.resumed_from {
                ctx.say(format!("{}: resumed from the checkpoint at step {s}", r.label(i)));
            }
            if fin.resumed_from.is_none() {
                crate::speed::record(
                    store.root(),
                    &crate::speed::Sample {
                        scheme: sim.time.scheme.clone(),
                        adaptive: sim.time.tolerance.is_some(),
                        points: sim.grid.len(),
                        t_end: sim.time.t_end,
                        wall_s: t0.elapsed().as_secs_f64(),
                        threads: rayon::current_num_threads(),
                    },
                );
            }
            let pending = store.begin(hash)?;
            write_run(&pending.writer(), sim, &work, &fin)?;
            let path = pending.commit(&provenance(ctx, r, i, t0.elapsed().as_secs_f64()))?;
            crate::xdmf::write_fields_xdmf(store, hash, sim)?;
            drop(work);
            std::fs::remove_dir_all(&work_path).with_context(|| format!("removing {}", work_path.display()))?;
            let _ = std::fs::remove_file(store.failed_path(hash));
            Ok(path)
        }
        Err(err @ RunError::BlowUp { .. }) => {
            let RunError::BlowUp {
                step,
                time,
                dt,
                field,
                i: gi,
                j: gj,
                value,
                ref last_good,
            } = err
            else {
                unreachable!()
            };
            let pending = store.begin_failed(hash)?;
            {
                let w = pending.writer();
                write_fields(&w, &[(time - dt, (**last_good).clone())])?;
                write_common(&w, sim)?;
                write_series(&w, &work.read_series(sim.grid)?, sim.grid)?;
                w.attr_str("/", "error", &err.to_string())?;
                for (k, v) in [
                    ("failed_step", step as f64),
                    ("failed_time", time),
                    ("failed_i", gi as f64),
                    ("failed_j", gj as f64),
                    ("failed_value", value),
                ] {
                    w.attr_f64("/", k, v)?;
                }
                w.attr_str("/", "failed_field", field)?;
            }
            let failed = pending.commit(&provenance(ctx, r, i, t0.elapsed().as_secs_f64()))?;
            drop(work);
            let _ = std::fs::remove_dir_all(&work_path);
            anyhow::bail!(
                "{err}; recorded as failed (not cached) with the last good state in {}",
                failed.display()
            )
        }
        Err(e) => Err(e.into()),
    }
}
