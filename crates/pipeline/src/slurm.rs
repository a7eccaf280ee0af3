//! The Slurm executor: a plan of missing runs becomes one
//! `sbatch --array` job whose tasks each execute `chunk` runs through
//! `run-hash`. Slurm does the scheduling; nothing of ours runs in between.
//!
//! Files, all next to the cache (which the nodes share):
//!
//! ```text
//! <cache>/plans/<name>.json                 the plan (name = <selection>-<profile>)
//! <cache>/slurm/<name>/xtask                 the binary the tasks run (a copy, so a rebuild cannot change a running sweep)
//! <cache>/slurm/<name>/job.sh                the batch script
//! <cache>/slurm/<name>/submissions.jsonl     one line per submission: job id, chunk, hashes
//! <cache>/slurm/<name>/logs/task-<job>_<i>.log
//! ```
//!
//! Every result is written under a temporary name and renamed; a hash is
//! computed under an exclusive `flock` of `<cache>/runs/.<hash>.lock`, so two
//! tasks (or a task and a local run) never compute one hash at once: the
//! second fails, says why, and a resubmission picks up what is still missing.

use crate::catalog::Catalog;
use crate::context::Context;
use crate::ensure::{Computed, Executor};
use crate::job::Job;
use crate::plan::Plan;
use crate::resolved::resolve_set;
use anyhow::{bail, Context as _, Result};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use store::Store;

pub fn dir(ctx: &Context, name: &str) -> PathBuf {
    ctx.cache.join("slurm").join(name)
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Submission {
    pub job_id: String,
    pub chunk: usize,
    pub hashes: Vec<String>,
    pub submitted_utc: String,
    pub plan: PathBuf,
}

/// What `run-hash` did with one hash.
#[derive(Debug, PartialEq)]
pub enum RunOutcome {
    AlreadyCached,
    Computed,
}

/// Computes one job of a plan into the store, under the hash's lock, from
/// the job alone (no manifest is read).
pub fn run_hash(ctx: &Context, store: &Store, run: &Job) -> Result<RunOutcome> {
    if crate::compute::served_from_cache(store, &run.hash) {
        return Ok(RunOutcome::AlreadyCached);
    }
    run.check()?;
    let lock = match store.lock(&run.hash, false) {
        Ok(l) => l,
        Err(store::StoreError::Busy { path }) => bail!(
            "{} ({}): another process is computing this hash ({} is locked); not computing it twice",
            run.label,
            run.hash,
            path.display()
        ),
        Err(e) => return Err(e.into()),
    };
    if crate::compute::served_locked(store, &run.hash, &lock) {
        return Ok(RunOutcome::AlreadyCached);
    }
    crate::compute::compute_locked(ctx, store, &lock, run)
        .with_context(|| format!("computing {} ({})", run.label, run.hash))?;
    drop(lock);
    Ok(RunOutcome::Computed)
}

/// The jobs `run-hash` computes: task `task`'s share of the plan at `plan`
/// (`chunk` runs per task), the named `hashes` of that plan, or, without a
/// plan, each hash found among the points of every experiment under
/// `profile`. An error names a hash that is in neither.
pub fn jobs_to_run(
    ctx: &Context,
    hashes: &[String],
    plan: Option<&Path>,
    task: Option<usize>,
    chunk: usize,
    profile: &str,
) -> Result<Vec<Job>> {
    Ok(match (plan, task) {
        (Some(p), Some(t)) => {
            let plan = crate::plan::read(p)?;
            task_runs(&plan, t, chunk)?.to_vec()
        }
        (Some(p), None) => {
            let plan = crate::plan::read(p)?;
            hashes
                .iter()
                .map(|h| {
                    plan.runs
                        .iter()
                        .find(|r| &r.hash == h)
                        .cloned()
                        .ok_or_else(|| anyhow::anyhow!("{}: no run with hash {h}", p.display()))
                })
                .collect::<Result<_>>()?
        }
        (None, _) => hashes
            .iter()
            .map(|h| find_job(ctx, h, profile))
            .collect::<Result<_>>()?,
    })
}

/// Finds `hash` among the points of every experiment under `profile`
/// (cached or not: `run-hash` then reports it cached).
fn find_job(ctx: &Context, hash: &str, profile: &str) -> Result<Job> {
    let catalog = Catalog::load(&ctx.experiments)?;
    for m in &catalog.manifests {
        let r = resolve_set(m, profile, &ctx.overrides)?;
        if let Some(i) = r.points.iter().position(|p| p.hash == *hash) {
            return Ok(Job::of(&r, i));
        }
    }
    bail!(
        "no point of any experiment in {} hashes to {hash} under profile {profile:?}",
        ctx.experiments.display()
    )
}

/// The runs of array task `index` with `chunk` runs per task. An index
/// past the plan's last task is an error (in checked arithmetic: a product
/// that overflows must not wrap round to task 0 and compute its runs).
pub(crate) fn task_runs(plan: &Plan, index: usize, chunk: usize) -> Result<&[Job]> {
    let n = plan.runs.len();
    if chunk == 0 {
        bail!("--chunk: expected a positive number of runs per task, got 0");
    }
    let tasks = n.div_ceil(chunk);
    match index.checked_mul(chunk) {
        Some(start) if start < n => Ok(&plan.runs[start..(start + chunk).min(n)]),
        _ => bail!(
            "--task-index {index} with --chunk {chunk}: the plan has {n} run(s), so task indices 0 to {} (none past the last)",
            tasks.saturating_sub(1)
        ),
    }
}

fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', "'\\''"))
}

/// Writes the batch script, copies the binary, submits the array and
/// records the submission. With `wait`, blocks until the job has ended
/// (`sbatch --wait`) and returns whether every task succeeded.
pub fn submit(
    ctx: &Context,
    plan: &Plan,
    plan_path: &Path,
    chunk: usize,
    sbatch_args: &[String],
    wait: bool,
) -> Result<(Submission, Option<bool>)> {
    let name = plan.name();
    let d = dir(ctx, &name);
    let logs = d.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("creating {}", logs.display()))?;
    let exe = std::env::current_exe().context("locating this binary")?;
    let bin = d.join("xtask");
    durable::copy(&exe, &bin).with_context(|| format!("copying {}", exe.display()))?;
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let script = format!(
        "#!/bin/sh\n\
         # Written by `xtask reproduce-figure --executor slurm`: task i runs the plan's\n\
         # runs i·chunk … i·chunk + chunk − 1 through `run-hash`.\n\
         #SBATCH --job-name=active-shell-{name}\n\
         #SBATCH --output={logs}/task-%A_%a.log\n\
         exec {bin} --cache-dir {cache} --experiments {exp} --threads \"${{SLURM_CPUS_PER_TASK:-1}}\" --quiet \\\n\
         \x20   run-hash --plan {plan} --task-index \"$SLURM_ARRAY_TASK_ID\" --chunk {chunk}\n",
        logs = abs(&logs).display(),
        bin = shell_quote(&abs(&bin).display().to_string()),
        cache = shell_quote(&abs(&ctx.cache).display().to_string()),
        exp = shell_quote(&abs(&ctx.experiments).display().to_string()),
        plan = shell_quote(&abs(plan_path).display().to_string()),
    );
    let job = d.join("job.sh");
    std::fs::write(&job, script).with_context(|| format!("writing {}", job.display()))?;
    let tasks = plan.runs.len().div_ceil(chunk);
    let mut cmd = Command::new("sbatch");
    cmd.arg("--parsable").arg(format!("--array=0-{}", tasks - 1));
    if wait {
        cmd.arg("--wait");
    }
    cmd.args(sbatch_args).arg(&job);
    let child = cmd
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::inherit())
        .spawn()
        .context("running sbatch (is Slurm installed and on PATH?)")?;
    let out = child.wait_with_output().context("waiting for sbatch")?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    let job_id = stdout
        .lines()
        .find_map(|l| {
            l.split(';')
                .next()
                .filter(|s| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit()))
        })
        .map(str::to_string);
    let Some(job_id) = job_id else {
        bail!("sbatch did not submit the job (exit {:?}): {stdout}", out.status.code());
    };
    let sub = Submission {
        job_id,
        chunk,
        hashes: plan.runs.iter().map(|r| r.hash.clone()).collect(),
        submitted_utc: store::provenance::now_utc(),
        plan: plan_path.to_path_buf(),
    };
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(d.join("submissions.jsonl"))?;
    f.write_all(format!("{}\n", serde_json::to_string(&sub)?).as_bytes())?;
    Ok((sub, wait.then(|| out.status.success())))
}

/// The Slurm executor: the jobs become a plan (`<selection>-<profile>`)
/// and one array job whose task `i` runs jobs `i·chunk …` through
/// `run-hash`. With `wait` it returns what every job gave once the array
/// has ended (a job whose result is not in the store failed, and its error
/// names the task's log); without, it returns nothing: the jobs are queued
/// and a later call finds them cached.
pub struct Slurm {
    pub selection: String,
    pub profile: String,
    pub chunk: usize,
    pub sbatch_args: Vec<String>,
    pub wait: bool,
}

impl Slurm {
    fn submit_jobs(&self, ctx: &Context, jobs: &[Job]) -> Result<(Submission, Option<bool>)> {
        let plan = Plan::new(&self.selection, &self.profile, jobs.to_vec());
        let path = crate::plan::write(ctx, &plan)?;
        let (sub, ok) = submit(ctx, &plan, &path, self.chunk, &self.sbatch_args, self.wait)?;
        ctx.control.display.note(&format!(
            "{}: submitted job {} ({} task(s) for {} run(s)); logs in {}",
            plan.name(),
            sub.job_id,
            jobs.len().div_ceil(self.chunk),
            jobs.len(),
            dir(ctx, &plan.name()).join("logs").display()
        ));
        Ok((sub, ok))
    }

    /// The log of the task that ran job `k` of a submission.
    fn log_of(&self, ctx: &Context, sub: &Submission, k: usize) -> PathBuf {
        dir(ctx, &crate::plan::name(&self.selection, &self.profile))
            .join("logs")
            .join(format!("task-{}_{}.log", sub.job_id, k / sub.chunk.max(1)))
    }
}

impl Executor for Slurm {
    fn execute(&self, ctx: &Context, store: &Store, jobs: &[Job]) -> std::collections::HashMap<String, Computed> {
        let mut done = std::collections::HashMap::new();
        let sub = match self.submit_jobs(ctx, jobs) {
            Ok((sub, Some(_))) => sub,
            Ok((_, None)) => return done,
            Err(e) => {
                // Nothing was submitted: every job failed the same way.
                let why = crate::errors::describe(&e);
                for j in jobs {
                    done.insert(j.hash.clone(), Err(anyhow::anyhow!("{}: {why}", j.label)));
                }
                return done;
            }
        };
        for (k, j) in jobs.iter().enumerate() {
            let res = if crate::compute::served_from_cache(store, &j.hash) {
                Ok((store.path_of(&j.hash), 0.0, true))
            } else {
                Err(anyhow::anyhow!(
                    "{} ({}): its Slurm task did not store it; see {}",
                    j.label,
                    j.hash,
                    self.log_of(ctx, &sub, k).display()
                ))
            };
            done.insert(j.hash.clone(), res);
        }
        done
    }
}

pub fn last_submission(ctx: &Context, name: &str) -> Option<Submission> {
    durable::read_text_capped(&dir(ctx, name).join("submissions.jsonl"), 64 << 20)
        .ok()?
        .lines()
        .rev()
        .find_map(|l| serde_json::from_str(l).ok())
}

/// States of the job's array tasks still known to Slurm, by task index
/// (`squeue`; finished tasks are absent). `None` if squeue cannot be run.
pub(crate) fn queued_tasks(job_id: &str) -> Option<std::collections::HashMap<usize, String>> {
    let out = Command::new("squeue")
        .args(["-h", "-r", "-j", job_id, "-o", "%K %T"])
        .output()
        .ok()?;
    // squeue exits non-zero for a job it no longer knows: nothing queued.
    let text = String::from_utf8_lossy(&out.stdout);
    Some(
        text.lines()
            .filter_map(|l| {
                let mut it = l.split_whitespace();
                Some((it.next()?.parse().ok()?, it.next()?.to_string()))
            })
            .collect(),
    )
}

/// Done / running / pending / failed counts of a submission's runs.
#[derive(Debug, Default, Serialize, PartialEq)]
pub struct Progress {
    pub job_id: String,
    pub done: usize,
    pub running: usize,
    pub pending: usize,
    pub failed: usize,
    /// Log files of tasks with a failed run.
    pub failed_logs: Vec<PathBuf>,
    pub squeue_available: bool,
}

pub fn progress(ctx: &Context, store: &Store, name: &str, sub: &Submission) -> Progress {
    let queued = queued_tasks(&sub.job_id);
    let mut p = Progress {
        job_id: sub.job_id.clone(),
        squeue_available: queued.is_some(),
        ..Default::default()
    };
    let queued = queued.unwrap_or_default();
    for (k, h) in sub.hashes.iter().enumerate() {
        let task = k / sub.chunk.max(1);
        if store.is_cached(h) {
            p.done += 1;
            continue;
        }
        match queued.get(&task).map(String::as_str) {
            Some("RUNNING") | Some("COMPLETING") => p.running += 1,
            Some(_) => p.pending += 1,
            None => {
                p.failed += 1;
                let log = dir(ctx, name)
                    .join("logs")
                    .join(format!("task-{}_{task}.log", sub.job_id));
                if !p.failed_logs.contains(&log) {
                    p.failed_logs.push(log);
                }
            }
        }
    }
    p
}
