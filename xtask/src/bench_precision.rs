//! The single-precision schemes next to the f64 ones, in `cargo xtask
//! bench`'s one run (docs/solver.md, "Single precision"): time per step and
//! per stage at three grids on one and two threads against each
//! precision's traffic floor, then a full-length run end to end in both.
//!
//! The physics is the caller's (`cargo xtask bench`'s Fig. 2a-like point),
//! handed in as [`Physics`].
//!
//! The schemes are built as their generic types (`Fd2Euler<f32>`,
//! `Rkc2<f32>`), not through the registry's f64 interface, which would
//! widen the state at every step.

use model::initial::Initial;
use model::{Coefficients, Fields, Grid, ModelParams, Real, Rhs};
use solver::rkc::Rkc2;
use solver::scheme::{Fd2Euler, Scheme};
use std::time::Instant;

/// Bytes a value moves per Euler step in place (read and written once)
/// and per fused RKC stage (a pair reads `Y0`, `F(Y0)`, `Yⱼ₋₁`, `Yⱼ₋₂` and
/// writes two states: six values per two stages), in units of the value's size.
const EULER_VALUES: f64 = 2.0;
const RKC_STAGE_VALUES: f64 = 3.0;

/// The model and initial state every row is measured on.
pub type Physics = fn() -> (ModelParams, Initial);

/// The state of `physics` in precision `T` on an `nz × ns` grid.
fn state<T: Real>(physics: Physics, nz: usize, ns: usize) -> (Rhs<T>, Fields<T>) {
    let grid = Grid::new(nz, ns, nz as f64, 100.0);
    let (params, init) = physics();
    let rhs = Rhs::<T>::new(grid, Coefficients::new(&params, 0.0), rayon::current_num_threads());
    (rhs, init.build(grid).cast())
}

/// Seconds per step, best of three segments of `steps` after a warm-up,
/// and the stage count.
fn per_step<T: Real>(
    physics: Physics,
    mut scheme: Box<dyn Scheme<T>>,
    (nz, ns): (usize, usize),
    dt: f64,
    steps: usize,
) -> (f64, usize) {
    let (rhs, mut f) = state::<T>(physics, nz, ns);
    let mut next = Fields::zeros(f.grid);
    scheme.prepare(&rhs, &f, dt);
    for _ in 0..steps / 10 + 1 {
        scheme.step(&rhs, &mut f, &mut next, dt).expect("stable");
    }
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t0 = Instant::now();
        for _ in 0..steps {
            scheme.step(&rhs, &mut f, &mut next, dt).expect("stable");
        }
        best = best.min(t0.elapsed().as_secs_f64() / steps as f64);
    }
    (best, scheme.stages().unwrap_or(1))
}

/// Where a row of the table is measured: the physics, the grid, the pool
/// and the triad bandwidth the floor is set by.
struct Cell {
    physics: Physics,
    n: usize,
    threads: usize,
    bandwidth: f64,
}

impl Cell {
    /// One row: `make`'s scheme in `T`, `steps` steps of `dt`; a step or
    /// stage moves `values_per_stage` values of each field. Seconds per step.
    fn row<T: Real>(
        &self,
        name: &str,
        make: fn() -> Box<dyn Scheme<T>>,
        dt: f64,
        steps: usize,
        values_per_stage: f64,
    ) -> f64 {
        let n = self.n;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(self.threads)
            .build()
            .expect("pool");
        let (s, stages) = pool.install(|| per_step::<T>(self.physics, make(), (n, n), dt, steps));
        let per_stage = s / stages as f64;
        let floor = values_per_stage * 5.0 * T::BYTES as f64 * (n * n) as f64 / self.bandwidth;
        println!(
            "  {:>9} {:>7} {:<14} {:>9.3} {:>7} {:>11.3} {:>10.3} {:>8.0}%",
            format!("{n}x{n}"),
            self.threads,
            name,
            s * 1e3,
            stages,
            per_stage * 1e3,
            floor * 1e3,
            100.0 * floor / per_stage
        );
        s
    }
}

/// The kernel table: both schemes in both precisions at 256², 614², 1228²
/// on each thread count, with each precision's floor, and the f64 ÷ f32
/// ratio of every pair measured side by side in the same pass.
/// Returns fd2-euler's seconds per step at 614² on the most threads, f64
/// and f32, for the external anchors.
pub fn table(physics: Physics, bandwidths: &[(usize, f64)], quick: bool) -> (f64, f64) {
    println!("single precision against f64 (fd2-euler dt = 0.05; fixed-step fd2-rkc2 dt = 5; floors at the triad bandwidth):");
    println!(
        "  {:>9} {:>7} {:<14} {:>9} {:>7} {:>11} {:>10} {:>9}",
        "grid", "threads", "scheme", "ms/step", "stages", "ms/stage", "floor ms", "of floor"
    );
    let mut ratios = Vec::new();
    for &(n, steps) in &[(256usize, 400usize), (614, 60), (1228, 15)] {
        let steps = if quick { steps / 10 + 1 } else { steps };
        for &(threads, bw) in bandwidths {
            let cell = Cell {
                physics,
                n,
                threads,
                bandwidth: bw,
            };
            let e64 = cell.row::<f64>(
                "fd2-euler",
                || Box::new(Fd2Euler::<f64>::default()),
                0.05,
                steps,
                EULER_VALUES,
            );
            let e32 = cell.row::<f32>(
                "fd2-euler-f32",
                || Box::new(Fd2Euler::<f32>::default()),
                0.05,
                steps,
                EULER_VALUES,
            );
            let rsteps = (steps / 8).max(2);
            let r64 = cell.row::<f64>(
                "fd2-rkc2",
                || Box::new(Rkc2::<f64>::default()),
                5.0,
                rsteps,
                RKC_STAGE_VALUES,
            );
            let r32 = cell.row::<f32>(
                "fd2-rkc2-f32",
                || Box::new(Rkc2::<f32>::default()),
                5.0,
                rsteps,
                RKC_STAGE_VALUES,
            );
            ratios.push((n, threads, e64 / e32, r64 / r32, e64, e32));
        }
    }
    println!("  f64 time ÷ f32 time, same grid and threads:");
    for &(n, threads, e, r, _, _) in &ratios {
        println!("    {n:>4}² on {threads}: fd2-euler {e:.2}×, fd2-rkc2 {r:.2}×");
    }
    ratios
        .iter()
        .rev()
        .find(|r| r.0 == 614)
        .map_or((f64::NAN, f64::NAN), |r| (r.4, r.5))
}

/// numpy and JAX (f64 and f32) stepping the same equations at 614²
/// (`xtask/bench/fd2_euler_anchor.py`, run by `$ACTIVE_SHELL_BENCH_PYTHON`
/// or `python3`), against fd2-euler's `ours = (f64, f32)` seconds per step.
pub fn anchors(ours: (f64, f64), quick: bool) {
    let python = std::env::var("ACTIVE_SHELL_BENCH_PYTHON").unwrap_or_else(|_| "python3".into());
    let script = crate::commands::workspace_root().join("xtask/bench/fd2_euler_anchor.py");
    let steps = if quick { "3" } else { "20" };
    println!(
        "external anchors: the same fd2-euler step at 614x614 ({python} {}):",
        script.display()
    );
    let out = std::process::Command::new(&python)
        .arg(&script)
        .args(["614", steps])
        .output();
    let text = match out {
        Ok(o) if o.status.success() => String::from_utf8_lossy(&o.stdout).into_owned(),
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr);
            let last = err.lines().last().unwrap_or("no message");
            println!("    skipped: the script failed ({last}); set ACTIVE_SHELL_BENCH_PYTHON to a python with numpy (and jax)");
            return;
        }
        Err(e) => {
            println!("    skipped: cannot run {python}: {e}");
            return;
        }
    };
    for line in text.lines() {
        let parts: Vec<&str> = line.split_whitespace().collect();
        match parts.as_slice() {
            ["anchor", lib, "unavailable"] => println!("    {lib}: not installed for {python}"),
            ["anchor", lib, precision, ms] => {
                let ms: f64 = ms.parse().unwrap_or(f64::NAN);
                let own = if *precision == "f32" { ours.1 } else { ours.0 };
                println!(
                    "    {lib:<6} {precision}: {ms:>8.2} ms/step; fd2-euler{} here is {:.1}× faster",
                    if *precision == "f32" { "-f32" } else { "" },
                    ms / (own * 1e3)
                );
            }
            _ => {}
        }
    }
}

/// A full-length run end to end (the paper's domain `Lz = 614`, `R = 100`,
/// at 307², Fig. 2a's physics, adaptive at tolerance 1e-5 as the `full307`
/// profile runs it) in both precisions, one after the other on all threads:
/// frames, series and checkpoints included.
pub fn full_length(physics: Physics, t_end: f64) {
    use solver::checkpoint::WorkDir;
    use solver::run::{run, Control, Silent, SimSpec, TimeSpec};
    let (model, mut init) = physics();
    init.director_deg = 90.0;
    let grid = Grid::new(307, 307, 614.0, 100.0);
    println!("full-length run end to end: 307x307, Lz = 614, Fig. 2a physics, T = {t_end}, tolerance 1e-5:");
    let mut times = Vec::new();
    for scheme in ["fd2-rkc2", "fd2-rkc2-f32"] {
        let spec = SimSpec {
            model,
            grid,
            time: TimeSpec {
                scheme: scheme.into(),
                dt: 0.1,
                t_end,
                save_every: 1500.0,
                series_every: 50.0,
                tolerance: Some(1e-5),
                dt_max: None,
            },
            initial: init.clone(),
        };
        let dir = tempfile::tempdir().expect("temporary directory");
        let work = WorkDir::open(dir.path()).expect("work directory");
        let t0 = Instant::now();
        let fin = run(&spec, &work, &Control::default(), &Silent).expect("the benchmark run");
        let secs = t0.elapsed().as_secs_f64();
        let last = work.read_series(grid).expect("series");
        let end = &last.last().expect("rows").scalars;
        println!(
            "    {scheme:<13} {:>6} steps, {:>3} rejected, {:>7.1} s; at T: rms w {:.4e}, φ_w {:.2}°, anisotropy {:.3}",
            fin.steps,
            fin.rejected,
            secs,
            end.w_rms,
            end.phi_w.to_degrees(),
            end.w_anisotropy
        );
        times.push(secs);
    }
    println!("    f64 ÷ f32, end to end: {:.2}×", times[0] / times[1]);
}
