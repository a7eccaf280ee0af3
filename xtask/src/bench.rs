//! `cargo xtask bench`: the solver's speed against this machine's memory
//! bandwidth, all in one run so the ratios are honest.
//!
//! A step must at least read and write the five fields, 80 bytes per point,
//! so `80·N / triad bandwidth` is a floor no implementation can beat; the
//! fraction of it reached says how much is left on the table.

use model::initial::{Initial, Noise};
use model::{Coefficients, Fields, Grid, ModelParams, Pressure, Rhs};
use rayon::prelude::*;
use solver::scheme::{by_name, Fd2Euler, Scheme};
use std::time::Instant;

/// Best-of-5 STREAM triad `a = b + s·c` bandwidth in bytes/s on `threads`
/// (24 bytes per element, as STREAM counts).
pub fn triad_bandwidth(threads: usize) -> f64 {
    let n = 1 << 25;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut a = vec![0.0f64; n];
        let b = vec![1.0f64; n];
        let c = vec![2.0f64; n];
        let chunk = n / (threads * 8);
        let mut best = f64::INFINITY;
        for _ in 0..6 {
            let t0 = Instant::now();
            a.par_chunks_mut(chunk)
                .zip(b.par_chunks(chunk))
                .zip(c.par_chunks(chunk))
                .for_each(|((a, b), c)| {
                    for ((x, y), z) in a.iter_mut().zip(b).zip(c) {
                        *x = y + 3.0 * z;
                    }
                });
            best = best.min(t0.elapsed().as_secs_f64());
        }
        std::hint::black_box(&a);
        24.0 * n as f64 / best
    })
}

/// Fig. 2a-like physics and initial state: docs/model.md §4, ζ = −0.04,
/// λ = 0.01, p = 0, director at 45°, noise 1e-3 on w.
fn fig2a_like() -> (ModelParams, Initial) {
    let params = ModelParams {
        zeta: -0.04,
        lambda: 0.01,
        pressure: Pressure::Value(0.0),
        ..ModelParams::default()
    };
    let init = Initial {
        director_deg: 45.0,
        q0: std::f64::consts::FRAC_1_SQRT_2,
        disorder: None,
        modes: vec![],
        noise: Some(Noise {
            fields: vec!["w".into()],
            amplitude: 1e-3,
            seed: 1,
        }),
    };
    (params, init)
}

/// The Fig. 2a-like state on an `nz × ns` grid (`Lz = nz`, `R = 100`),
/// its strips sized for the pool it is built in.
pub(crate) fn state(nz: usize, ns: usize) -> (Rhs, Fields) {
    let grid = Grid::new(nz, ns, nz as f64, 100.0);
    let (params, init) = fig2a_like();
    (
        Rhs::new(grid, Coefficients::new(&params, 0.0), rayon::current_num_threads()),
        init.build(grid),
    )
}

/// Seconds per fd2-euler step, best of three timed runs of `steps` steps.
pub fn seconds_per_step(nz: usize, ns: usize, threads: usize, steps: usize) -> f64 {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    pool.install(|| {
        let (rhs, mut f) = state(nz, ns);
        let mut next = Fields::zeros(f.grid);
        let mut scheme = Fd2Euler::default();
        for _ in 0..steps / 10 + 1 {
            scheme.step(&rhs, &mut f, &mut next, 0.05).expect("stable");
        }
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t0 = Instant::now();
            for _ in 0..steps {
                scheme.step(&rhs, &mut f, &mut next, 0.05).expect("stable");
            }
            best = best.min(t0.elapsed().as_secs_f64() / steps as f64);
        }
        best
    })
}

/// Seconds per step of a registered scheme at `dt` (best of two timed
/// segments of `steps`, after a first step that sets the scheme up) and the
/// stage count where the scheme has one.
fn scheme_step_time(name: &str, dt: f64, steps: usize) -> (f64, Option<usize>) {
    step_time(by_name(name).expect("registered scheme"), dt, steps)
}

/// [`scheme_step_time`] of a scheme given.
fn step_time(mut scheme: Box<dyn Scheme>, dt: f64, steps: usize) -> (f64, Option<usize>) {
    let (rhs, mut f) = state(614, 614);
    let mut next = Fields::zeros(f.grid);
    scheme.step(&rhs, &mut f, &mut next, dt).expect("stable");
    let mut best = f64::INFINITY;
    for _ in 0..2 {
        let t0 = Instant::now();
        for _ in 0..steps {
            scheme.step(&rhs, &mut f, &mut next, dt).expect("stable");
        }
        best = best.min(t0.elapsed().as_secs_f64() / steps as f64);
    }
    (best, scheme.stages())
}

pub fn run(quick: bool) -> i32 {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads: Vec<usize> = if cores >= 2 { vec![1, 2] } else { vec![1] };
    println!("fd2-euler benchmark (one run, this machine: {cores} cores)");
    let bw: Vec<(usize, f64)> = threads.iter().map(|&t| (t, triad_bandwidth(t))).collect();
    for (t, b) in &bw {
        println!("  STREAM-like triad, {t} thread(s): {:.1} GB/s", b / 1e9);
    }
    println!(
        "  {:>9} {:>7} {:>11} {:>16} {:>15} {:>10}",
        "grid", "threads", "ms/step", "point-steps/s", "floor ms/step", "of floor"
    );
    for &(nz, ns, steps) in &[
        (614usize, 614usize, if quick { 20 } else { 200 }),
        (256, 256, if quick { 100 } else { 1000 }),
        // States of 60 MB each, far beyond the L3: the rate per point says
        // whether the step is bound by memory or by arithmetic.
        (1228, 1228, if quick { 5 } else { 50 }),
    ] {
        for &(t, b) in &bw {
            let s = seconds_per_step(nz, ns, t, steps);
            let n = (nz * ns) as f64;
            let floor = 80.0 * n / b;
            println!(
                "  {:>9} {:>7} {:>11.3} {:>16.3e} {:>15.3} {:>9.0}%",
                format!("{nz}x{ns}"),
                t,
                s * 1e3,
                n / s,
                floor * 1e3,
                100.0 * floor / s
            );
        }
    }
    let euler_614 = crate::bench_precision::table(fig2a_like, &bw, quick);
    crate::bench_precision::anchors(euler_614, quick);
    let t_end = 25_000.0;
    println!(
        "  time to T = {t_end} at 614x614 on {} thread(s), Fig. 2a-like state (extrapolated from timed segments):",
        threads.last().unwrap_or(&1)
    );
    let mut euler_step = f64::NAN;
    for &(name, dt) in &[
        ("fd2-euler", 0.05),
        ("fd2-euler", 0.2),
        ("fd2-rkc2", 1.0),
        ("fd2-rkc2", 2.0),
        ("fd2-rkc2", 5.0),
    ] {
        let steps = if quick { 3 } else { 30 };
        let (per, stages) = scheme_step_time(name, dt, steps);
        let n = (t_end / dt).round();
        let stage_note = stages.map_or(String::new(), |s| format!(", {s} stages"));
        if name == "fd2-euler" && dt == 0.05 {
            euler_step = per;
        }
        println!(
            "    {name:<10} dt = {dt:<5} {:>8.2} ms/step{stage_note:<12} {:>8} steps → {:>6.1} min",
            per * 1e3,
            n,
            n * per / 60.0
        );
        if let Some(s) = stages {
            // A step is F(yₙ), the first stage's update and s − 1 fused stages.
            println!(
                "      one stage ≈ {:.2} ms = {:.2} fd2-euler steps",
                per * 1e3 / s as f64,
                per / s as f64 / euler_step
            );
        }
    }
    println!("  (fixed-step fd2-rkc2 is stability-limited here, not accuracy-validated at these steps)");
    fused_against_single_stages(if quick { 3 } else { 30 });
    kernel_alone(
        threads.last().copied().unwrap_or(1),
        bw.last().map_or(f64::NAN, |b| b.1),
        if quick { 20 } else { 200 },
    );
    series_row_costs(if quick { 3 } else { 20 });
    if !quick {
        let (secs, steps, rejected) = adaptive_paper_run(t_end);
        println!(
            "    fd2-rkc2   tolerance 1e-5 (adaptive), measured end to end: {steps} steps, {rejected} rejected → {:.1} min",
            secs / 60.0
        );
        crate::bench_precision::full_length(fig2a_like, 100_000.0);
    }
    0
}

/// The 8-stage `fd2-rkc2` step (`dt = 5`) with stages fused in pairs (the
/// default) and with every stage its own sweep, alternately, best of three
/// rounds: the same bits (a test), different memory traffic.
fn fused_against_single_stages(steps: usize) {
    let (mut fused, mut single) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        fused = fused.min(step_time(Box::new(solver::rkc::Rkc2::default()), 5.0, steps).0);
        single = single.min(step_time(Box::new(solver::rkc::Rkc2::with_single_stages()), 5.0, steps).0);
    }
    println!(
        "    fd2-rkc2   dt = 5: stages fused in pairs {:.2} ms/step, single stages {:.2} ms/step ({:.2})",
        fused * 1e3,
        single * 1e3,
        fused / single
    );
}

/// Takes the rates and drops them: what the kernel costs without a scheme's
/// memory traffic (the rate rows still go to the strip's scratch).
struct Discard;

impl model::Sink for Discard {
    fn q_row(&self, _: usize, rate: [&[f64]; 2], _: [&mut [f64]; 2]) -> bool {
        rate[0][0].is_finite()
    }
    fn uvw_row(&self, _: usize, rate: [&[f64]; 3], _: [&mut [f64]; 3]) -> bool {
        rate[0][0].is_finite()
    }
}

/// The Euler step as it was before it stepped in place: `y + dt·F(y)` into
/// a second array (the same values bit for bit).
struct EulerOutOfPlace<'a> {
    old: &'a Fields,
    dt: f64,
}

impl EulerOutOfPlace<'_> {
    fn write(&self, f: model::Field, i: usize, rate: &[f64], out: &mut [f64]) -> bool {
        let ns = self.old.grid.ns;
        let old = &self.old.get(f)[i * ns..(i + 1) * ns];
        let mut ok = true;
        for ((x, a), b) in out.iter_mut().zip(old).zip(rate) {
            *x = a + self.dt * b;
            ok &= x.abs() <= 1e8;
        }
        ok
    }
}

impl model::Sink for EulerOutOfPlace<'_> {
    fn q_row(&self, i: usize, [r1, r2]: [&[f64]; 2], [o1, o2]: [&mut [f64]; 2]) -> bool {
        self.write(model::Field::Q1, i, r1, o1) & self.write(model::Field::Q2, i, r2, o2)
    }
    fn uvw_row(&self, i: usize, [ru, rv, rw]: [&[f64]; 3], [ou, ov, ow]: [&mut [f64]; 3]) -> bool {
        self.write(model::Field::U, i, ru, ou)
            & self.write(model::Field::V, i, rv, ov)
            & self.write(model::Field::W, i, rw, ow)
    }
}

/// The kernel alone at 614² (its input stays put, so it is read from the
/// cache where it fits) against an `fd2-euler` step, alternately, best of
/// `steps`, and the memory-traffic floors of a step and of an RKC stage at
/// the triad bandwidth `bw`: an Euler step reads and writes the five fields
/// (80 B a point, as STREAM counts), an RKC stage reads four states (`Y0`,
/// `F(Y0)`, `Yⱼ₋₁`, `Yⱼ₋₂`) and writes one (200 B). Where the kernel alone
/// takes about as long as the step's floor, the step is as fast as their
/// overlap allows; a stage cannot beat `200/80` of the step's floor, whatever
/// the kernel.
fn kernel_alone(threads: usize, bw: f64, steps: usize) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("pool");
    let (kernel, step, out_of_place) = pool.install(|| {
        let (rhs, mut f) = state(614, 614);
        let mut next = Fields::zeros(f.grid);
        let mut scratch = Fields::zeros(f.grid);
        let mut euler = Fd2Euler::default();
        let (mut kernel, mut step, mut out_of_place) = (f64::INFINITY, f64::INFINITY, f64::INFINITY);
        for _ in 0..3 {
            let t0 = Instant::now();
            for _ in 0..steps {
                assert!(rhs.apply(&f, &mut scratch, &Discard), "finite rates");
            }
            kernel = kernel.min(t0.elapsed().as_secs_f64() / steps as f64);
            let t0 = Instant::now();
            for _ in 0..steps {
                euler.step(&rhs, &mut f, &mut next, 0.05).expect("stable");
            }
            step = step.min(t0.elapsed().as_secs_f64() / steps as f64);
            let t0 = Instant::now();
            for _ in 0..steps {
                assert!(
                    rhs.apply(&f, &mut next, &EulerOutOfPlace { old: &f, dt: 0.05 }),
                    "stable"
                );
                std::mem::swap(&mut f, &mut next);
            }
            out_of_place = out_of_place.min(t0.elapsed().as_secs_f64() / steps as f64);
        }
        (kernel, step, out_of_place)
    });
    let n = 614.0 * 614.0;
    println!("  where an fd2-euler step's time goes at 614x614 on {threads} thread(s):");
    println!(
        "    the kernel alone (rates dropped)     {:>7.3} ms = {:.2} of the step ({:.3} ms)",
        kernel * 1e3,
        kernel / step,
        step * 1e3
    );
    println!(
        "    the step out of place (two arrays)   {:>7.3} ms: in place it takes {:.2} of that",
        out_of_place * 1e3,
        step / out_of_place
    );
    println!(
        "    traffic floor of a step (80 B/pt)    {:>7.3} ms;  of an RKC stage (200 B/pt) {:.3} ms",
        80.0 * n / bw * 1e3,
        200.0 * n / bw * 1e3
    );
}

/// What one series row costs at 614², diagnostic by diagnostic (best of
/// `reps`): an adaptive run records one every `series_every` whatever its
/// steps, so at the `paper` profile's long steps the rows are a fifth of a
/// run.
fn series_row_costs(reps: usize) {
    use model::diagnostics::{deformation_texture, dissipation_at, free_energy, kymograph_lines, summary, uniformity};
    let (rhs, f) = state(614, 614);
    let (params, _) = fig2a_like();
    let mut scratch = Fields::zeros(f.grid);
    let s = summary(&f);
    let best = |g: &mut dyn FnMut()| {
        (0..reps.max(1))
            .map(|_| {
                let t0 = Instant::now();
                g();
                t0.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let parts: [(&str, f64); 6] = [
        (
            "dissipation (the rates)",
            best(&mut || {
                std::hint::black_box(dissipation_at(&rhs, &f, &mut scratch, &params));
            }),
        ),
        (
            "free energy",
            best(&mut || {
                std::hint::black_box(free_energy(&f, &rhs.coef));
            }),
        ),
        (
            "summary (means, rms w, ψ̄)",
            best(&mut || {
                std::hint::black_box(summary(&f));
            }),
        ),
        (
            "texture (φ_w)",
            best(&mut || {
                std::hint::black_box(deformation_texture(&f));
            }),
        ),
        (
            "uniformity",
            best(&mut || {
                std::hint::black_box(uniformity(&f, &s));
            }),
        ),
        (
            "kymograph lines",
            best(&mut || {
                std::hint::black_box(kymograph_lines(&f));
            }),
        ),
    ];
    let total: f64 = parts.iter().map(|p| p.1).sum();
    println!("  one series row at 614x614: {:.2} ms", total * 1e3);
    for (name, t) in parts {
        println!("    {name:<28} {:>7.2} ms", t * 1e3);
    }
}

/// The Fig. 2a-like run on the paper's grid to `t_end`, adaptive fd2-rkc2 at
/// tolerance 1e-5 as the `paper` profile runs it, in a temporary work
/// directory; `(seconds, steps, rejected)`.
fn adaptive_paper_run(t_end: f64) -> (f64, u64, u64) {
    use solver::checkpoint::WorkDir;
    use solver::run::{run, Control, Silent, SimSpec, TimeSpec};
    let (model, init) = fig2a_like();
    let grid = Grid::new(614, 614, 614.0, 100.0);
    let spec = SimSpec {
        model,
        grid,
        time: TimeSpec {
            scheme: "fd2-rkc2".into(),
            dt: 0.1,
            t_end,
            save_every: t_end / 5.0,
            series_every: 50.0,
            tolerance: Some(1e-5),
            dt_max: None,
        },
        initial: init,
    };
    let dir = tempfile::tempdir().expect("temporary directory");
    let work = WorkDir::open(dir.path()).expect("work directory");
    let t0 = Instant::now();
    let fin = run(&spec, &work, &Control::default(), &Silent).expect("the benchmark run");
    (t0.elapsed().as_secs_f64(), fin.steps, fin.rejected)
}
