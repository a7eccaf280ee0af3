//! `cargo xtask bench --side-by-side`: the throughput of a sweep of runs,
//! one thread each side by side against all threads one run after another,
//! grid by grid, in one run. The pipeline's executor chooses between the two
//! by grid size (`pipeline::ensure::SIDE_BY_SIDE_MAX_POINTS`); this table is
//! what that threshold stands on, and the last line says whether the
//! measurement agrees with it.

use model::Fields;
use solver::scheme::{Fd2Euler, Scheme};
use std::sync::Barrier;
use std::time::Instant;

/// Wall seconds for `runs` runs of `steps` fd2-euler steps each on an
/// `nz × ns` grid: one after another on `threads` threads, or (`side`) each
/// on its own one-thread pool, all at once. Best of `rounds`.
fn sweep_seconds(nz: usize, ns: usize, runs: usize, steps: usize, threads: usize, side: bool, rounds: usize) -> f64 {
    let one_run = |pool: &rayon::ThreadPool, start: &Barrier| {
        pool.install(|| {
            let (rhs, mut f) = crate::bench::state(nz, ns);
            let mut next = Fields::zeros(f.grid);
            let mut scheme = Fd2Euler::default();
            // One step to fault the pages in before the clock starts.
            scheme.step(&rhs, &mut f, &mut next, 0.05).expect("stable");
            start.wait();
            for _ in 0..steps {
                scheme.step(&rhs, &mut f, &mut next, 0.05).expect("stable");
            }
            std::hint::black_box(&f);
        })
    };
    let pool = |n: usize| rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("pool");
    let mut best = f64::INFINITY;
    for _ in 0..rounds {
        let secs = if side {
            let start = Barrier::new(runs + 1);
            std::thread::scope(|s| {
                for _ in 0..runs {
                    s.spawn(|| one_run(&pool(1), &start));
                }
                start.wait();
                let t0 = Instant::now();
                // The scope joins every run before it returns.
                t0
            })
            .elapsed()
            .as_secs_f64()
        } else {
            let p = pool(threads);
            let mut total = 0.0;
            for _ in 0..runs {
                let start = Barrier::new(2);
                total += std::thread::scope(|s| {
                    s.spawn(|| one_run(&p, &start));
                    start.wait();
                    Instant::now()
                })
                .elapsed()
                .as_secs_f64();
            }
            total
        };
        best = best.min(secs);
    }
    best
}

/// The table, for grids from a quick Fig. 2 run to the paper's 614².
pub fn run(quick: bool) -> i32 {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    if cores < 2 {
        println!("side-by-side benchmark: one core, nothing to compare");
        return 0;
    }
    let runs = cores;
    println!(
        "sweep throughput on this machine ({cores} cores): {runs} runs of fd2-euler steps, \
         one thread each side by side against {cores} threads one run after another (best of 3)"
    );
    println!(
        "  {:>9} {:>9} {:>7} {:>15} {:>15} {:>13}",
        "grid", "points", "steps", "one after other", "side by side", "side/other"
    );
    let mut crossover = None;
    let limit = pipeline::ensure::SIDE_BY_SIDE_MAX_POINTS;
    let mut agrees = true;
    for &(nz, ns) in &[
        (77usize, 307usize),
        (154, 154),
        (154, 614),
        (307, 307),
        (434, 434),
        (614, 614),
    ] {
        let points = nz * ns;
        // About the same work per row: 2·10⁸ point-steps (quick: 2·10⁷).
        let steps = ((if quick { 2e7 } else { 2e8 }) / points as f64).round().max(5.0) as usize;
        let seq = sweep_seconds(nz, ns, runs, steps, cores, false, 3);
        let side = sweep_seconds(nz, ns, runs, steps, cores, true, 3);
        // Point-steps per second of the whole sweep, each way.
        let rate = |s: f64| (runs * steps * points) as f64 / s;
        let gain = seq / side;
        println!(
            "  {:>9} {:>9} {:>7} {:>12.3e}/s {:>12.3e}/s {:>12.2}×",
            format!("{nz}x{ns}"),
            points,
            steps,
            rate(seq),
            rate(side),
            gain
        );
        if gain < 0.95 && crossover.is_none() {
            crossover = Some(points);
        }
        // The executor goes side by side up to `limit` points; within 5 %
        // either way is as good (runs drift more than that between rounds).
        agrees &= if points <= limit { gain >= 0.95 } else { gain <= 1.05 };
    }
    match crossover {
        Some(p) => println!("  side by side is more than 5 % slower from {p} points"),
        None => println!("  side by side is at least as fast (within 5 %) on every grid measured"),
    }
    println!(
        "  the executor runs grids of at most {limit} points side by side: {}",
        if agrees {
            "the faster way on every grid above"
        } else {
            "NOT the faster way on every grid above (see the ratios)"
        }
    );
    match end_to_end(quick) {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {}", crate::terminal::describe(&e));
            2
        }
    }
}

/// A sweep of `runs` seeds on an `nz × ns` grid of the paper's length, the
/// study profile's scheme (`fd2-rkc2`, tolerance 1e-5) to `t_end`, as a
/// manifest.
fn sweep_manifest(nz: usize, ns: usize, t_end: f64, runs: usize) -> String {
    let seeds: Vec<String> = (1..=runs).map(|s| s.to_string()).collect();
    format!(
        "[experiment]\nid = \"sweep-throughput\"\n\n[model]\nzeta = -0.04\nlambda = 0.01\npressure = 0.0\n\n\
         [grid]\nnz = {nz}\nns = {ns}\nlz = 614.0\n\n\
         [time]\nscheme = \"fd2-rkc2\"\ndt = 0.1\ntolerance = 1e-5\nt_end = {t_end:?}\nsave_every = {t_end:?}\nseries_every = 100.0\n\n\
         [initial]\ndirector_deg = 90.0\nnoise = {{ fields = [\"w\"], amplitude = 1e-3, seed = 1 }}\n\n\
         [sweep]\nmode = \"product\"\nseed = [{}]\n",
        seeds.join(", ")
    )
}

/// Wall seconds of the whole sweep through the pipeline (runs, series,
/// frames, result files) in a fresh cache, by `executor`.
fn sweep_end_to_end(text: &str, threads: usize, executor: &dyn pipeline::ensure::Executor) -> anyhow::Result<f64> {
    let dir = tempfile::tempdir()?;
    let manifest = dir.path().join("sweep.toml");
    std::fs::write(&manifest, text)?;
    let ctx = pipeline::Context {
        cache: dir.path().join("cache"),
        figures: dir.path().join("figures"),
        experiments: dir.path().to_path_buf(),
        control: pipeline::Control {
            threads,
            ..pipeline::Control::quiet()
        },
        ..pipeline::Context::in_workspace(&crate::commands::workspace_root())
    };
    let store = store::Store::open(&ctx.cache)?;
    let r = pipeline::resolved::resolve(&spec::load_manifest(&manifest)?, "quick")?;
    let rs = [&r];
    let missing = pipeline::ensure::missing(&store, &rs, false);
    let jobs = pipeline::job::Job::all_of(&rs, &missing, false);
    let t0 = Instant::now();
    pipeline::ensure::ensure_with(&ctx, &store, &rs, &jobs, executor)?;
    Ok(t0.elapsed().as_secs_f64())
}

/// The same comparison end to end: a sweep of real runs through the
/// pipeline's two local executors, each in a fresh cache.
pub fn end_to_end(quick: bool) -> anyhow::Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let runs = 2 * cores;
    let t_end = if quick { 500.0 } else { 5000.0 };
    println!(
        "  end to end: {runs} runs of the paper's length (Lz = 614), fd2-rkc2 tolerance 1e-5 to T = {t_end}, \
         through the pipeline's executors (one fresh cache each)"
    );
    println!(
        "  {:>9} {:>15} {:>15} {:>13}",
        "grid", "one after other", "side by side", "side/other"
    );
    for &(nz, ns) in &[(154usize, 154usize), (307, 307)] {
        let text = sweep_manifest(nz, ns, t_end, runs);
        let seq = sweep_end_to_end(&text, cores, &pipeline::ensure::OneAtATime)?;
        let side = sweep_end_to_end(&text, cores, &pipeline::ensure::SideBySide)?;
        println!(
            "  {:>9} {:>13.1} s {:>13.1} s {:>12.2}×",
            format!("{nz}x{ns}"),
            seq,
            side,
            seq / side
        );
    }
    Ok(())
}
