//! The solver checked against physics (docs/model.md §7):
//! growth rates against the exact discrete linearisation, the gradient-flow
//! dissipation identity, symmetries, determinism and convergence. Every test
//! loops over all registered schemes where the property holds for them.

use linear::discrete::{leading_eigenvalue, operator, slaved_rate, Spacing, Symbols};
use model::diagnostics::{dissipation, free_energy};
use model::initial::{Initial, Mode};
use model::{Coefficients, Fields, Grid, ModelParams, Pressure, Rhs};
use solver::run::resolve_pressure;
use solver::scheme::{by_name, entry, Fd2Euler, Precision, Scheme, SchemeEntry, C};
use std::f64::consts::{FRAC_1_SQRT_2, PI};

fn mode(field: &str, amplitude: f64, m: i64, n: i64, phase: f64) -> Mode {
    Mode {
        field: field.into(),
        amplitude,
        m,
        n,
        phase,
    }
}

struct Setup {
    params: ModelParams,
    grid: Grid,
    initial: Initial,
}

impl Setup {
    fn rhs(&self, f: &Fields) -> Rhs {
        let mut p = self.params;
        p.pressure = Pressure::Value(resolve_pressure(&self.params, f));
        Rhs::new(
            self.grid,
            Coefficients::new(&p, resolve_pressure(&self.params, f)),
            rayon::current_num_threads(),
        )
    }
}

/// `|Σ w e^{−iθ}|` of mode (m, n).
fn amplitude(f: &Fields, m: i64, n: i64) -> f64 {
    let g = f.grid;
    let (kz, ks) = (2.0 * PI * m as f64 / g.lz, n as f64 / g.radius);
    let (mut re, mut im) = (0.0, 0.0);
    for (i, z) in g.z().iter().enumerate() {
        for (j, s) in g.s().iter().enumerate() {
            let th = kz * z + ks * s;
            re += f.w[i * g.ns + j] * th.cos();
            im -= f.w[i * g.ns + j] * th.sin();
        }
    }
    (re * re + im * im).sqrt()
}

/// A throwaway scheme, as a contributor would add one (docs/architecture.md,
/// "Extending"): Heun's explicit trapezoid rule, order 2, in a few lines
/// and one registry entry. It is not registered in the solver, but every
/// test here runs it with the registered ones, which shows that a new
/// scheme is checked by everything without writing a test.
mod heun {
    use model::{Fields, Rhs};
    use solver::scheme::{Make, Scheme, SchemeEntry, StepFailure, C};

    #[derive(Default)]
    pub struct Heun {
        k1: Option<Fields>,
        k2: Option<Fields>,
    }

    impl Scheme for Heun {
        fn step(&mut self, rhs: &Rhs, state: &mut Fields, next: &mut Fields, dt: f64) -> Result<(), StepFailure> {
            let k1 = self.k1.get_or_insert_with(|| Fields::zeros(state.grid));
            let k2 = self.k2.get_or_insert_with(|| Fields::zeros(state.grid));
            if !rhs.rates(state, k1) {
                return Err(StepFailure);
            }
            for f in model::Field::ALL {
                for ((n, y), k) in next.get_mut(f).iter_mut().zip(state.get(f)).zip(k1.get(f)) {
                    *n = y + dt * k;
                }
            }
            if !rhs.rates(next, k2) {
                return Err(StepFailure);
            }
            for f in model::Field::ALL {
                let (a, b) = (k1.get(f), k2.get(f));
                for (j, n) in next.get_mut(f).iter_mut().enumerate() {
                    *n = state.get(f)[j] + 0.5 * dt * (a[j] + b[j]);
                }
            }
            std::mem::swap(state, next);
            Ok(())
        }

        fn amplification(&self, z: C) -> C {
            C::ONE + z + z * z * 0.5
        }
    }

    pub static ENTRY: SchemeEntry = SchemeEntry {
        name: "test-heun",
        order: 2,
        adaptive: false,
        test_dt: 0.1,
        make: Make::F64(|| Box::new(Heun::default())),
    };
}

/// The registered schemes and the throwaway one.
fn schemes() -> Vec<&'static SchemeEntry> {
    solver::SCHEMES.iter().chain([&heun::ENTRY]).collect()
}

/// A registered scheme, prepared for `rhs` from `initial` as a run does.
fn prepared(e: &SchemeEntry, rhs: &Rhs, initial: &Fields, dt: f64) -> Box<dyn Scheme> {
    let mut scheme = e.instantiate();
    scheme.prepare(rhs, initial, dt);
    scheme
}

fn advance(scheme: &mut dyn Scheme, rhs: &Rhs, f: &mut Fields, next: &mut Fields, dt: f64, steps: usize) {
    for _ in 0..steps {
        scheme.step(rhs, f, next, dt).expect("stable step");
    }
}

/// The initial amplitude of the single mode. f64: 1e-8, deep in the
/// linear regime. f32: 1e-5, where the nonlinear correction to the rate is
/// ~1e-9 relative. The f32 kernel forms its stresses about the ordered
/// state (`model::rhs::reference`), so a perturbation is resolved relative
/// to itself, not to the base stress `ζh q` it rides on; before it did,
/// the mode had to start at 1e-4 and the rate was still off by 4e-4 at
/// 1e-5. Measured, relative error of the first case: fd2-euler-f32 7.2e-7
/// at 1e-5, 8.1e-7 at 1e-6, 2.2e-5 at 1e-3 (nonlinearity).
fn growth_amplitude(e: &SchemeEntry) -> f64 {
    match e.precision() {
        Precision::F64 => 1e-8,
        Precision::F32 => 1e-5,
    }
}

/// The relative error of a measured growth rate that the check allows:
/// 1e-6 in f64 (the schemes reach ~1e-9); 1e-5 in f32.
fn growth_tolerance(e: &SchemeEntry) -> f64 {
    match e.precision() {
        Precision::F64 => 1e-6,
        Precision::F32 => 1e-5,
    }
}

/// The absolute error of a rate below which an f32 scheme cannot go: every
/// stage rounds every value once, a relative error of at most `u` a stage,
/// so a mode's rate may be off by up to `s·u/dt` if the roundings line up.
/// Only a slowly growing mode at a small step comes near it: measured,
/// fd2-euler-f32 at dt = 0.1 on (ζ, ψ) = (0.04, 30°), mode (2, 30), σ =
/// 6.6e-4: 8.8e-5 relative, 0.10 of the floor (2.8e-4 at dt = 0.05, 1.2e-5
/// at 0.2, 3.6e-7 at 0.4), and (0.03, 10°), mode (3, 5): 3.2e-5; the other
/// cases, and every case of fd2-rkc2-f32 (dt = 1), are within 3.7e-6
/// relative. Zero in f64.
///
/// The test allows a fifth of the floor, not all of it: the worst case
/// measured is 0.10 of it, while an error that rounds the same way every
/// stage (RKC's stage weights summing to `1 ± u`, before they were made
/// consistent) put every case at 0.25–0.35 of it, which must fail.
fn rounding_floor(e: &SchemeEntry, scheme: &dyn Scheme, dt: f64) -> f64 {
    match e.precision() {
        Precision::F64 => 0.0,
        Precision::F32 => scheme.stages().unwrap_or(1) as f64 * e.precision().unit_roundoff() / dt,
    }
}

/// docs/model.md §5 in the scheme's own discretisation: a single mode on the
/// uniform state grows, per step, by the scheme's amplification `R(dt·λ)`
/// of the exact eigenvalues `λ` of the fd2 linear operator (to 1e-6), and
/// that rate tends to `λ` at the scheme's order.
#[test]
fn single_mode_growth_is_each_schemes_amplification_of_the_discrete_eigenvalues() {
    // (ζ, ψ°, m, n): axial, circumferential and helical modes, extensile and
    // contractile, ψ ∈ {0, 30, ±45, 60, 90}; balanced pressure, λ = 0.
    let cases = [
        (0.04, 0.0, 4, 0),
        (-0.04, 90.0, 4, 0),
        (-0.04, 0.0, 0, 39),
        (0.04, 90.0, 0, 30),
        (-0.04, -45.0, 2, 20),
        (0.04, 30.0, 2, 30),
        (-0.04, 60.0, 4, -23),
        (0.04, 45.0, 3, 20),
        (0.03, 10.0, 3, 5),
    ];
    let grid = Grid::new(64, 256, 64.0, 100.0);
    for e in schemes() {
        let dt = e.test_dt;
        for (zeta, psi_deg, m, n) in cases {
            let params = ModelParams {
                zeta,
                lambda: 0.0,
                pressure: Pressure::Balanced,
                ..ModelParams::default()
            };
            let s = Setup {
                params,
                grid,
                initial: Initial {
                    director_deg: psi_deg,
                    q0: FRAC_1_SQRT_2,
                    disorder: None,
                    modes: vec![mode("w", growth_amplitude(e), m, n, 0.3)],
                    noise: None,
                },
            };
            let mut f = s.initial.build(grid);
            let rhs = s.rhs(&f);
            let mut next = Fields::zeros(grid);
            let mut scheme = prepared(e, &rhs, &f, dt);
            // Let the in-plane transients (rates ≲ −0.05) die out over 400
            // time units, then fit over 200.
            let (warm, fit) = ((400.0 / dt) as usize, (200.0 / dt) as usize);
            advance(scheme.as_mut(), &rhs, &mut f, &mut next, dt, warm);
            let a1 = amplitude(&f, m, n);
            advance(scheme.as_mut(), &rhs, &mut f, &mut next, dt, fit);
            let measured = (amplitude(&f, m, n) / a1).ln() / (fit as f64 * dt);
            let sym = Symbols::fd2(
                &Spacing {
                    dz: grid.dz(),
                    ds: grid.ds(),
                    lz: grid.lz,
                },
                grid.radius,
                m,
                n,
            );
            let op = operator(&params, FRAC_1_SQRT_2, psi_deg.to_radians(), &sym);
            let expected = op
                .complex_eigenvalues()
                .iter()
                .map(|l| {
                    let z = C {
                        re: dt * l.re,
                        im: dt * l.im,
                    };
                    scheme.amplification(z).norm().ln() / dt
                })
                .fold(f64::NEG_INFINITY, f64::max);
            let case = format!("{}: ζ={zeta} ψ={psi_deg} ({m},{n}) dt={dt}", e.name);
            assert!(expected > 0.0, "{case} should grow");
            let rel = (measured - expected).abs() / expected.abs();
            let floor = rounding_floor(e, scheme.as_ref(), dt);
            assert!(
                rel <= growth_tolerance(e) || (measured - expected).abs() <= floor / 5.0,
                "{case}: measured {measured:.12e}, R(dt·λ) gives {expected:.12e} (rel {rel:.1e}, rounding floor {floor:.1e})"
            );
            // The scheme's rate tends to the eigenvalue at its order.
            let lambda = leading_eigenvalue(&op).re;
            let bound = dt.powi(e.order as i32) * lambda.abs().powi(e.order as i32 + 1);
            assert!((expected - lambda).abs() <= bound, "{case}: {expected} vs {lambda}");
            // docs/model.md §5 with the scheme's symbols (in-plane slaved, director frozen).
            let slaved = slaved_rate(&params, FRAC_1_SQRT_2, psi_deg.to_radians(), &sym);
            assert!(
                (lambda - slaved).abs() <= 0.01 * slaved.abs(),
                "§5 limit: {lambda} vs slaved {slaved}"
            );
        }
    }
}

/// A smooth state with every field excited, near the ordered state.
fn smooth_random_state(grid: Grid) -> Initial {
    let mut modes = vec![];
    let mut seed = 12345u64;
    let mut rnd = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
    };
    for field in ["u", "v", "w", "q1", "q2"] {
        for (m, n) in [(1, 0), (0, 1), (1, 1), (2, -1), (1, 3)] {
            let amp = if field.starts_with('q') { 0.05 } else { 0.2 };
            modes.push(mode(field, amp * rnd(), m, n, 6.0 * rnd()));
        }
    }
    let _ = grid;
    Initial {
        director_deg: 20.0,
        q0: FRAC_1_SQRT_2,
        disorder: None,
        modes,
        noise: None,
    }
}

fn gradient_flow_params() -> ModelParams {
    // ζ̃ = 0 ⇔ ζ = −λ (docs/model.md §3), p = 0.
    ModelParams {
        zeta: -0.05,
        lambda: 0.05,
        pressure: Pressure::Value(0.0),
        ..ModelParams::default()
    }
}

fn along(f: &Fields, r: &Fields, eps: f64) -> Fields {
    let mut g = f.clone();
    for fl in model::Field::ALL {
        for (x, d) in g.get_mut(fl).iter_mut().zip(r.get(fl)) {
            *x += eps * d;
        }
    }
    g
}

/// `dF/dt` at `f` along the rates `r`: central differences in ε,
/// Richardson-extrapolated (error O(ε⁴)); F is computed by independent code.
fn dfdt_along(f: &Fields, r: &Fields, coef: &Coefficients) -> f64 {
    let d = |eps: f64| (free_energy(&along(f, r, eps), coef) - free_energy(&along(f, r, -eps), coef)) / (2.0 * eps);
    let eps = 1e-3;
    (4.0 * d(eps / 2.0) - d(eps)) / 3.0
}

#[test]
fn gradient_flow_obeys_the_dissipation_identity() {
    let grid = Grid::new(32, 48, 32.0, 8.0);
    let params = gradient_flow_params();
    let f = smooth_random_state(grid).build(grid);
    let coef = Coefficients::new(&params, 0.0);
    let rhs = Rhs::new(grid, coef, rayon::current_num_threads());
    let mut r = Fields::zeros(grid);
    assert!(rhs.rates(&f, &mut r));
    let diss = dissipation(&r, &params);
    let dfdt = dfdt_along(&f, &r, &coef);
    let rel = (dfdt + diss).abs() / diss;
    assert!(diss > 0.0);
    assert!(
        rel <= 1e-8,
        "dF/dt = {dfdt:.12e}, −dissipation = {:.12e}, rel {rel:.2e}",
        -diss
    );

    // A sign error in a coupling term breaks the identity at O(1): flip λ in
    // the dynamics only (ζ̃ ≠ 0 then) and the same check fails.
    let mut wrong = params;
    wrong.zeta = 0.05;
    let rhs_w = Rhs::new(grid, Coefficients::new(&wrong, 0.0), rayon::current_num_threads());
    let mut rw = Fields::zeros(grid);
    rhs_w.rates(&f, &mut rw);
    let wrong_rel = (dfdt_along(&f, &rw, &coef) + dissipation(&rw, &params)).abs() / dissipation(&rw, &params);
    assert!(
        wrong_rel > 1e-4,
        "the identity should not hold off the gradient flow ({wrong_rel:e})"
    );
}

/// The dissipation identity with the rates of the f32 kernel: at the
/// state rounded to f32, `dF/dt` along the f32 rates (F and the derivative
/// in f64) is minus their dissipation to 1e-6, about 17 units of f32
/// roundoff: the f32 rates carry the kernel's rounding (measured here:
/// 1.2e-8, against 1e-8 allowed and ~1e-11 reached in f64). A sign error in
/// a coupling breaks the identity at O(1), as the f64 test shows.
#[test]
fn gradient_flow_obeys_the_dissipation_identity_in_f32() {
    let grid = Grid::new(32, 48, 32.0, 8.0);
    let params = gradient_flow_params();
    let f: Fields = smooth_random_state(grid).build(grid).cast::<f32>().cast();
    let coef = Coefficients::new(&params, 0.0);
    let rhs = Rhs::<f32>::new(grid, coef, rayon::current_num_threads());
    let mut r = Fields::<f32>::zeros(grid);
    assert!(rhs.rates(&f.cast(), &mut r));
    let r: Fields = r.cast();
    let diss = dissipation(&r, &params);
    let dfdt = dfdt_along(&f, &r, &coef);
    let rel = (dfdt + diss).abs() / diss;
    assert!(diss > 0.0);
    assert!(
        rel <= 1e-6,
        "f32: dF/dt = {dfdt:.12e}, −dissipation = {:.12e}, rel {rel:.2e}",
        -diss
    );
}

#[test]
fn gradient_flow_free_energy_never_increases() {
    let grid = Grid::new(32, 48, 32.0, 8.0);
    let params = gradient_flow_params();
    for e in schemes() {
        let name = e.name;
        let mut f = smooth_random_state(grid).build(grid);
        let coef = Coefficients::new(&params, 0.0);
        let rhs = Rhs::new(grid, coef, rayon::current_num_threads());
        let mut scheme = prepared(e, &rhs, &f, 0.02);
        let mut next = Fields::zeros(grid);
        let mut last = free_energy(&f, &coef);
        let first = last;
        // f64: rounding of F itself. f32: a step's rounding of the state
        // may move F by up to ~u relative either way (none rose by 1e-13
        // when measured, but nothing in f32 arithmetic promises that).
        let slack = match e.precision() {
            Precision::F64 => 1e-13,
            Precision::F32 => e.precision().unit_roundoff(),
        };
        for step in 0..3000 {
            scheme.step(&rhs, &mut f, &mut next, 0.02).unwrap();
            let now = free_energy(&f, &coef);
            assert!(
                now <= last + slack * last.abs(),
                "{name}: F rose at step {step}: {last} → {now}"
            );
            last = now;
        }
        assert!(last < first, "{name}: F should decrease");
    }
}

fn shifted(f: &Fields, di: usize, dj: usize) -> Fields {
    let g = f.grid;
    let mut out = Fields::zeros(g);
    for fl in model::Field::ALL {
        let (src, dst) = (f.get(fl).to_vec(), out.get_mut(fl));
        for i in 0..g.nz {
            for j in 0..g.ns {
                dst[((i + di) % g.nz) * g.ns + (j + dj) % g.ns] = src[i * g.ns + j];
            }
        }
    }
    out
}

fn mirrored(f: &Fields) -> Fields {
    let g = f.grid;
    let mut out = Fields::zeros(g);
    for fl in model::Field::ALL {
        let sign = if matches!(fl, model::Field::V | model::Field::Q2) {
            -1.0
        } else {
            1.0
        };
        let (src, dst) = (f.get(fl).to_vec(), out.get_mut(fl));
        for i in 0..g.nz {
            for j in 0..g.ns {
                dst[i * g.ns + (g.ns - j) % g.ns] = sign * src[i * g.ns + j];
            }
        }
    }
    out
}

/// `steps` steps of 0.05 of a registered scheme.
fn evolve(e: &SchemeEntry, params: &ModelParams, f0: &Fields, steps: usize) -> Fields {
    let mut f = f0.clone();
    let rhs = Rhs::new(
        f.grid,
        Coefficients::new(params, resolve_pressure(params, f0)),
        rayon::current_num_threads(),
    );
    let mut next = Fields::zeros(f.grid);
    let mut scheme = prepared(e, &rhs, f0, 0.05);
    advance(scheme.as_mut(), &rhs, &mut f, &mut next, 0.05, steps);
    f
}

fn bits(f: &Fields) -> Vec<u64> {
    model::Field::ALL
        .iter()
        .flat_map(|&fl| f.get(fl).iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        .collect()
}

#[test]
fn translations_and_the_mirror_commute_with_the_dynamics_exactly() {
    let grid = Grid::new(24, 40, 24.0, 10.0);
    let params = ModelParams {
        zeta: -0.04,
        lambda: -0.02,
        pressure: Pressure::Value(0.001),
        ..ModelParams::default()
    };
    let mut init = smooth_random_state(grid);
    init.noise = Some(model::initial::Noise {
        fields: vec!["w".into(), "q2".into()],
        amplitude: 0.01,
        seed: 3,
    });
    let f0 = init.build(grid);
    for e in schemes() {
        let ref_end = evolve(e, &params, &f0, 300);
        assert_eq!(
            bits(&evolve(e, &params, &shifted(&f0, 5, 0), 300)),
            bits(&shifted(&ref_end, 5, 0)),
            "{}: z translation",
            e.name
        );
        assert_eq!(
            bits(&evolve(e, &params, &shifted(&f0, 0, 7), 300)),
            bits(&shifted(&ref_end, 0, 7)),
            "{}: s translation",
            e.name
        );
        assert_eq!(
            bits(&evolve(e, &params, &mirrored(&f0), 300)),
            bits(&mirrored(&ref_end)),
            "{}: mirror s → −s, v → −v, q2 → −q2",
            e.name
        );
    }
}

#[test]
fn one_and_two_threads_give_bit_identical_fields() {
    let grid = Grid::new(40, 36, 40.0, 9.0);
    let params = ModelParams {
        zeta: -0.04,
        lambda: 0.01,
        pressure: Pressure::Balanced,
        ..ModelParams::default()
    };
    let mut init = smooth_random_state(grid);
    init.noise = Some(model::initial::Noise {
        fields: vec!["w".into(), "q1".into()],
        amplitude: 1e-3,
        seed: 7,
    });
    for e in schemes() {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| bits(&evolve(e, &params, &init.build(grid), 500)))
        };
        assert_eq!(run(1), run(2), "{}", e.name);
        assert_eq!(run(2), run(3), "{}", e.name);
    }
}

#[test]
fn spatial_convergence_is_second_order() {
    // A smooth solution on a small cylinder (R = 5) at three resolutions; the
    // same dt everywhere so the time error is common to all three.
    let params = ModelParams {
        R: 5.0,
        zeta: -0.04,
        lambda: -0.02,
        pressure: Pressure::Value(0.0),
        ..ModelParams::default()
    };
    let init = Initial {
        director_deg: 25.0,
        q0: FRAC_1_SQRT_2,
        disorder: None,
        modes: vec![
            mode("w", 0.1, 1, 1, 0.2),
            mode("u", 0.05, 1, 0, 1.0),
            mode("q2", 0.05, 0, 1, 0.5),
            mode("v", 0.05, 1, -1, 2.0),
        ],
        noise: None,
    };
    let solve = |n: usize| {
        let grid = Grid::new(n, n, 2.0 * PI * 5.0, 5.0);
        let f0 = init.build(grid);
        let rhs = Rhs::new(grid, Coefficients::new(&params, 0.0), rayon::current_num_threads());
        let mut f = f0;
        let mut next = Fields::zeros(grid);
        advance(&mut Fd2Euler::default(), &rhs, &mut f, &mut next, 2.5e-3, 400);
        f
    };
    let (a, b, c) = (solve(16), solve(32), solve(64));
    // Differences at the coarse points (every 2nd / 4th point of the finer grids).
    let diff = |x: &Fields, y: &Fields, stride: usize| {
        let (g, h) = (x.grid, y.grid);
        let mut m = 0.0f64;
        for i in 0..g.nz {
            for j in 0..g.ns {
                m = m.max((x.w[i * g.ns + j] - y.w[i * stride * h.ns + j * stride]).abs());
            }
        }
        m
    };
    let (e1, e2) = (diff(&a, &b, 2), diff(&b, &c, 2));
    let order = (e1 / e2).log2();
    assert!(
        (order - 2.0).abs() < 0.15,
        "observed order {order:.3} (errors {e1:.3e}, {e2:.3e})"
    );
}

/// The registry's data agree with the schemes: names unique and found,
/// and exactly the entries marked adaptive give an error estimate.
#[test]
fn every_registry_entry_is_what_its_scheme_does() {
    let grid = Grid::new(16, 16, 16.0, 4.0);
    let params = ModelParams::default();
    let mut f = smooth_random_state(grid).build(grid);
    let rhs = Rhs::new(
        grid,
        Coefficients::new(&params, resolve_pressure(&params, &f)),
        rayon::current_num_threads(),
    );
    let mut next = Fields::zeros(grid);
    for (k, e) in solver::SCHEMES.iter().enumerate() {
        assert!(std::ptr::eq(entry(e.name).unwrap(), e), "{} found as itself", e.name);
        assert!(
            solver::SCHEMES[..k].iter().all(|o| o.name != e.name),
            "{} twice",
            e.name
        );
        let mut scheme = prepared(e, &rhs, &f, 0.05);
        let estimate = scheme.attempt(&rhs, &mut f, &mut next, 0.05, 1e-5);
        assert_eq!(estimate.is_some(), e.adaptive, "{}: error estimate", e.name);
        assert!(e.order >= 1 && e.test_dt > 0.0);
    }
    assert!(by_name("rk4").is_none());
}

mod rkc2 {
    use super::*;
    use solver::rkc::Rkc2;

    fn smooth_problem() -> (Setup, f64) {
        let grid = Grid::new(32, 48, 32.0, 8.0);
        let params = ModelParams {
            zeta: -0.04,
            lambda: -0.02,
            pressure: Pressure::Value(0.0),
            ..ModelParams::default()
        };
        (
            Setup {
                params,
                grid,
                initial: smooth_random_state(grid),
            },
            8.0,
        )
    }

    fn solve(scheme: &mut dyn Scheme, dt: f64) -> Fields {
        let (s, t_end) = smooth_problem();
        let mut f = s.initial.build(s.grid);
        let rhs = s.rhs(&f);
        scheme.prepare(&rhs, &f, dt);
        let mut next = Fields::zeros(s.grid);
        advance(scheme, &rhs, &mut f, &mut next, dt, (t_end / dt).round() as usize);
        f
    }

    fn max_diff(a: &Fields, b: &Fields) -> f64 {
        model::Field::ALL
            .iter()
            .flat_map(|&fl| a.get(fl).iter().zip(b.get(fl)).map(|(x, y)| (x - y).abs()))
            .fold(0.0, f64::max)
    }

    /// The scheme a temporal error is measured against: itself, or for an
    /// f32 scheme its f64 twin, since 3 200 f32 steps of the reference
    /// accumulate rounding (4.6e-5 of the fields for fd2-rkc2-f32,
    /// measured) far beyond the time error they are to resolve.
    fn reference_of(e: &'static SchemeEntry) -> &'static SchemeEntry {
        match e.precision() {
            Precision::F64 => e,
            Precision::F32 => entry(e.name.trim_end_matches("-f32")).expect("every f32 scheme has an f64 twin"),
        }
    }

    /// Every scheme converges in time at its registered order on a smooth
    /// nonlinear problem: errors against its own run at dt = 0.0025 over
    /// three halvings from 0.2.
    #[test]
    fn temporal_order_is_each_schemes_order_over_three_halvings() {
        // From dt = 0.4 the first RKC2 halving is not yet asymptotic (order
        // 1.4 measured there: the stage count, and so the error constant,
        // changes with dt); from 0.2 down it is.
        let steps = [0.2, 0.1, 0.05, 0.025];
        let (_, t_end) = smooth_problem();
        for e in schemes() {
            let reference = solve(reference_of(e).instantiate().as_mut(), 0.0025);
            // The error at each step, and the scheme's stage count there.
            let errors_of = |e: &SchemeEntry| -> Vec<(f64, f64)> {
                steps
                    .iter()
                    .map(|&dt| {
                        let mut scheme = e.instantiate();
                        let err = max_diff(&solve(scheme.as_mut(), dt), &reference);
                        (err, scheme.stages().unwrap_or(1) as f64)
                    })
                    .collect()
            };
            let measured = errors_of(e);
            let errors: Vec<f64> = measured.iter().map(|m| m.0).collect();
            // f64: all three halvings. f32: every error is held to the f64
            // twin's plus the worst-case rounding of its steps, `n·s·u·max|y|`,
            // and the order is checked where the time error dominates:
            // fd2-euler-f32 over all three halvings (its error at dt = 0.025,
            // 6.5e-5, is far above rounding), fd2-rkc2-f32 over the first
            // only: the rounding its steps accumulate (measured 8e-7 at
            // dt = 0.05, 2.4e-6 at 0.025) passes its time error after 0.1
            // (1.4e-6).
            let halvings = match e.precision() {
                Precision::F64 => 3,
                Precision::F32 => {
                    let twin = errors_of(reference_of(e));
                    let size = max_diff(&reference, &Fields::zeros(reference.grid));
                    for ((&dt, &(err, stages)), &(exact, _)) in steps.iter().zip(&measured).zip(&twin) {
                        let rounding = (t_end / dt) * stages * e.precision().unit_roundoff() * size;
                        assert!(
                            (err - exact).abs() <= rounding,
                            "{}: dt = {dt}: error {err:.3e} against the f64 twin's {exact:.3e}, rounding bound {rounding:.1e}",
                            e.name
                        );
                    }
                    if e.order == 1 {
                        3
                    } else {
                        1
                    }
                }
            };
            for k in 0..halvings {
                let order = (errors[k] / errors[k + 1]).log2();
                assert!(
                    (order - f64::from(e.order)).abs() < 0.3,
                    "{}: dt halving {k}: order {order:.2} (errors {errors:?})",
                    e.name
                );
            }
        }
    }

    /// The dense output inside one accepted step of `h`
    /// from the smooth problem's start: its ends are the step's ends bit for
    /// bit, and its middle converges at third order (the cubic Hermite
    /// interpolant through a second-order step) against RKC2 at steps of
    /// h/256.
    #[test]
    fn dense_output_is_third_order_inside_a_step() {
        let (s, _) = smooth_problem();
        let y0 = s.initial.build(s.grid);
        let rhs = s.rhs(&y0);
        // From h = 0.4 the first halving is not yet asymptotic (order 1.95
        // measured; the stage count changes with h), as for the global order.
        let hs = [0.2, 0.1, 0.05, 0.025];
        let errors: Vec<f64> = hs
            .iter()
            .map(|&h| {
                let mut scheme = Rkc2::default();
                scheme.prepare(&rhs, &y0, h);
                let (mut y, mut next, mut out) = (y0.clone(), Fields::zeros(s.grid), Fields::zeros(s.grid));
                let err = scheme
                    .attempt(&rhs, &mut y, &mut next, h, 1e9)
                    .expect("adaptive")
                    .expect("stable");
                assert!(err <= 1.0, "accepted");
                scheme.interpolate(&y, 1.0, &mut out);
                assert_eq!(super::bits(&out), super::bits(&y), "θ = 1 is the step's end");
                scheme.interpolate(&y, 0.0, &mut out);
                assert_eq!(super::bits(&out), super::bits(&y0), "θ = 0 is the step's start");
                scheme.interpolate(&y, 0.5, &mut out);
                let mut reference = y0.clone();
                let mut fine = Rkc2::default();
                fine.prepare(&rhs, &y0, h / 256.0);
                advance(&mut fine, &rhs, &mut reference, &mut next, h / 256.0, 128);
                max_diff(&out, &reference)
            })
            .collect();
        for k in 0..hs.len() - 1 {
            let order = (errors[k] / errors[k + 1]).log2();
            assert!(
                (2.6..3.6).contains(&order),
                "halving {k}: order {order:.2} (errors {errors:?})"
            );
        }
    }

    #[test]
    fn agrees_with_fd2_euler_on_a_reduced_problem() {
        // Both schemes solve the same semi-discrete system: Euler at a small
        // step and RKC2 at a large one differ by their time errors only,
        // O(dt_euler) + O(dt_rkc²) ≈ 1e-3 of the fields here.
        let euler = solve(&mut Fd2Euler::default(), 0.002);
        let rkc = solve(&mut Rkc2::default(), 0.2);
        let scale = model::Field::ALL
            .iter()
            .flat_map(|&fl| euler.get(fl).iter().map(|x| x.abs()))
            .fold(0.0, f64::max);
        let rel = max_diff(&euler, &rkc) / scale;
        assert!(rel < 2e-3, "RKC2 (dt 0.2) vs Euler (dt 0.002): {rel:.2e}");
        let finer = solve(&mut Fd2Euler::default(), 0.001);
        assert!(
            max_diff(&euler, &finer) / scale < rel,
            "the difference should be Euler's error, not a discrepancy"
        );
    }
}

mod adaptive {
    use super::*;
    use solver::checkpoint::WorkDir;
    use solver::run::{run, Control, Silent, SimSpec, TimeSpec};

    fn spec(scheme: &str, dt: f64, tolerance: Option<f64>) -> SimSpec {
        let grid = Grid::new(32, 48, 32.0, 8.0);
        let model = ModelParams {
            zeta: -0.04,
            lambda: -0.02,
            pressure: Pressure::Value(0.0),
            ..ModelParams::default()
        };
        SimSpec {
            model,
            grid,
            time: TimeSpec {
                scheme: scheme.into(),
                dt,
                t_end: 40.0,
                save_every: 20.0,
                series_every: 2.0,
                tolerance,
                dt_max: None,
            },
            initial: smooth_random_state(grid),
        }
    }

    /// The final frame and the run's report.
    fn final_state(sp: &SimSpec) -> (Fields, solver::run::Finished, Vec<solver::checkpoint::SeriesRow>) {
        let dir = tempfile::tempdir().unwrap();
        let work = WorkDir::open(dir.path()).unwrap();
        let fin = run(
            sp,
            &work,
            &Control {
                checkpoint_every_steps: None,
                run_key: "t".into(),
                interrupt: None,
                threads: 0,
            },
            &Silent,
        )
        .unwrap();
        let (t, f) = work.read_frame(fin.frames - 1, sp.grid).unwrap();
        assert_eq!(t, sp.time.t_end, "the last frame is at t_end exactly");
        (f, fin, work.read_series(sp.grid).unwrap())
    }

    fn max_diff(a: &Fields, b: &Fields) -> f64 {
        model::Field::ALL
            .iter()
            .flat_map(|&fl| a.get(fl).iter().zip(b.get(fl)).map(|(x, y)| (x - y).abs()))
            .fold(0.0, f64::max)
    }

    #[test]
    fn the_tolerance_controls_the_error_against_a_fine_euler_reference() {
        let (reference, _, _) = final_state(&spec("fd2-euler", 0.0005, None));
        let mut errors = vec![];
        for tol in [1e-3, 1e-5, 1e-7] {
            let (f, fin, series) = final_state(&spec("fd2-rkc2", 0.01, Some(tol)));
            errors.push(max_diff(&f, &reference));
            // The dt history is in the series; steps grew past Euler's limit,
            // ended at frames (every 20) but not at rows (every 2), and the
            // rows are at exact multiples of the series interval all the same.
            let dts: Vec<f64> = series.iter().map(|r| r.scalars.dt).collect();
            assert!(dts.iter().skip(1).all(|&d| d > 0.0 && d <= 20.0 + 1e-12));
            let times: Vec<f64> = series.iter().map(|r| r.scalars.time).collect();
            assert_eq!(times, (0..=20).map(|k| 2.0 * k as f64).collect::<Vec<_>>());
            assert!(
                fin.steps > 0 && (fin.rejected as f64) < 0.5 * fin.steps as f64,
                "{fin:?}"
            );
        }
        assert!(
            errors[0] > errors[1] && errors[1] > errors[2],
            "errors should fall with the tolerance: {errors:?}"
        );
        // Euler's own error at dt = 5e-4 is ~1e-6 here, which floors the last.
        assert!(errors[1] < 1e-3, "{errors:?}");
    }

    #[test]
    fn gradient_flow_energy_never_increases_at_the_steps_the_controller_takes() {
        let mut sp = spec("fd2-rkc2", 0.01, Some(1e-5));
        sp.model = gradient_flow_params();
        sp.time.t_end = 400.0;
        sp.time.series_every = 1.0;
        let (_, fin, series) = final_state(&sp);
        let f: Vec<f64> = series.iter().map(|r| r.scalars.free_energy).collect();
        for (k, w) in f.windows(2).enumerate() {
            assert!(
                w[1] <= w[0] + 1e-13 * w[0].abs(),
                "F rose at sample {k}: {} → {}",
                w[0],
                w[1]
            );
        }
        assert!(f.last() < f.first());
        let dt_max = series.iter().map(|r| r.scalars.dt).fold(0.0, f64::max);
        assert!(
            dt_max >= 1.0 - 1e-12,
            "the controller should reach the sampling interval (max dt {dt_max}, {} steps)",
            fin.steps
        );
    }

    /// The series interval is output only: rows inside a
    /// step are the dense output, so sampling every 0.5 or every 5 gives the
    /// same steps and the same fields bit for bit, and the rows the two
    /// runs share (every 5) agree to the interpolant's accuracy.
    #[test]
    fn the_series_interval_does_not_change_the_run() {
        let run_with = |every: f64| {
            let mut sp = spec("fd2-rkc2", 0.01, Some(1e-5));
            sp.time.series_every = every;
            final_state(&sp)
        };
        let ((fine, fine_run, fine_rows), (coarse, coarse_run, coarse_rows)) = (run_with(0.5), run_with(5.0));
        assert_eq!(super::bits(&fine), super::bits(&coarse));
        assert_eq!(
            (fine_run.steps, fine_run.rejected),
            (coarse_run.steps, coarse_run.rejected)
        );
        assert_eq!((fine_rows.len(), coarse_rows.len()), (81, 9));
        let steps_longer_than_a_row = fine_rows.iter().filter(|r| r.scalars.dt > 0.5).count();
        assert!(steps_longer_than_a_row > 40, "the steps should outgrow the rows");
        for (k, c) in coarse_rows.iter().enumerate() {
            let f = &fine_rows[10 * k];
            assert_eq!(f.scalars.time, c.scalars.time);
            assert_eq!(
                f.scalars.free_energy.to_bits(),
                c.scalars.free_energy.to_bits(),
                "t = {}",
                c.scalars.time
            );
        }
    }

    #[test]
    fn fixed_step_schemes_refuse_a_tolerance_and_adaptive_runs_are_thread_independent() {
        let bits = |threads: usize, scheme: &str| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| {
                let (f, fin, series) = final_state(&spec(scheme, 0.01, Some(1e-5)));
                (
                    super::bits(&f),
                    fin.steps,
                    fin.rejected,
                    series.iter().map(|r| r.scalars.dt.to_bits()).collect::<Vec<_>>(),
                )
            })
        };
        for scheme in ["fd2-rkc2", "fd2-rkc2-f32"] {
            assert_eq!(bits(1, scheme), bits(2, scheme), "{scheme}");
        }
        let dir = tempfile::tempdir().unwrap();
        let work = WorkDir::open(dir.path()).unwrap();
        let r = run(
            &spec("fd2-euler", 0.01, Some(1e-5)),
            &work,
            &Control::default(),
            &Silent,
        );
        assert!(r.is_err(), "fd2-euler has no error estimate");
    }
}

mod nonlinear_equivalence {
    use super::*;
    use solver::checkpoint::WorkDir;
    use solver::run::{run, Control, Silent, SimSpec, TimeSpec};

    /// A Fig. 2a-like run (ζ = −0.04, λ = 0.01, director at 45°, noise on w)
    /// on a reduced cylinder, through linear growth into nonlinear saturation.
    fn spec(scheme: &str, dt: f64, tolerance: Option<f64>) -> SimSpec {
        let grid = Grid::new(64, 256, 64.0, 100.0);
        let model = ModelParams {
            zeta: -0.04,
            lambda: 0.01,
            pressure: Pressure::Value(0.0),
            ..ModelParams::default()
        };
        SimSpec {
            model,
            grid,
            time: TimeSpec {
                scheme: scheme.into(),
                dt,
                t_end: 6000.0,
                save_every: 1500.0,
                series_every: 50.0,
                tolerance,
                dt_max: None,
            },
            initial: Initial {
                director_deg: 45.0,
                q0: FRAC_1_SQRT_2,
                disorder: None,
                modes: vec![],
                noise: Some(model::initial::Noise {
                    fields: vec!["w".into()],
                    amplitude: 1e-3,
                    seed: 1,
                }),
            },
        }
    }

    fn frames_and_series(sp: &SimSpec) -> (Vec<Fields>, Vec<solver::checkpoint::SeriesRow>, u64) {
        let dir = tempfile::tempdir().unwrap();
        let work = WorkDir::open(dir.path()).unwrap();
        let fin = run(
            sp,
            &work,
            &Control {
                checkpoint_every_steps: None,
                run_key: "t".into(),
                interrupt: None,
                threads: 0,
            },
            &Silent,
        )
        .unwrap();
        let frames = (0..fin.frames)
            .map(|k| work.read_frame(k, sp.grid).unwrap().1)
            .collect();
        (frames, work.read_series(sp.grid).unwrap(), fin.steps)
    }

    #[test]
    fn adaptive_rkc2_reproduces_fd2_euler_into_the_nonlinear_regime() {
        // Euler at its largest stable step (dt = 0.2, measured on these grids) against RKC2
        // at tolerance 1e-5, as the paper profiles run it, with no dt_max.
        // The growth bound (σh ≤ 0.05, solver `growth_bound`) is what keeps
        // the growth phase accurate: the error estimate weighs errors by
        // tol·(1 + |y|), so while w is ~1e-4 it sees an absolute 1e-5 and
        // lets a mode growing at σ ≈ 1.7e-3 take steps of 400 (σh ≈ 0.7,
        // where RKC2's R(σh) is off e^{σh} by several per cent). Measured
        // here (max relative error of rms w over the series, and of w over
        // the frames): growth bound σh ≤ 0.05: 186 steps, 1.4e-3, 1.3e-3;
        // σh ≤ 0.1: 112, 5.5e-3, 4.9e-3; σh ≤ 0.2: 82, 1.9e-2, 1.7e-2; no
        // bound: 71, 5.9e-2, 5.3e-2 (this test fails); and the former
        // `dt_max = 50` of the paper profiles: 137, 2.2e-3, 1.9e-3.
        // fd2-rkc2-f32 is held to the same tolerances: its rounding (~1e-7
        // of the fields a step) is far below the time errors compared here.
        let (euler, es, _) = frames_and_series(&spec("fd2-euler", 0.2, None));
        for scheme in ["fd2-rkc2", "fd2-rkc2-f32"] {
            reproduces_euler(scheme, &euler, &es);
        }
    }

    fn reproduces_euler(scheme: &str, euler: &[Fields], es: &[solver::checkpoint::SeriesRow]) {
        let (rkc, rs, steps) = frames_and_series(&spec(scheme, 0.1, Some(1e-5)));
        assert!(steps < 400, "RKC2 should need few steps: {steps}");
        let w_rms_final = es.last().unwrap().scalars.w_rms;
        assert!(
            w_rms_final > 0.1,
            "the run should reach the nonlinear regime (rms w = {w_rms_final})"
        );
        // Series: rms w and mean orientation at every sample.
        for (a, b) in es.iter().zip(&rs) {
            assert_eq!(a.scalars.time, b.scalars.time);
            assert!(
                (a.scalars.w_rms - b.scalars.w_rms).abs() <= 5e-3 * a.scalars.w_rms.abs() + 1e-9,
                "{scheme}: t = {}: rms w {} vs {}",
                a.scalars.time,
                a.scalars.w_rms,
                b.scalars.w_rms
            );
            assert!(
                (a.scalars.psi_mean - b.scalars.psi_mean).abs() <= 1e-4,
                "{scheme}: t = {}: ψ̄ {} vs {}",
                a.scalars.time,
                a.scalars.psi_mean,
                b.scalars.psi_mean
            );
        }
        // Fields at every frame: relative to the largest |w|, 1e-2. Most of
        // the difference is Euler's own O(dt = 0.2) error in the growth phase.
        for (k, (a, b)) in euler.iter().zip(&rkc).enumerate() {
            let scale = a.w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            let diff = a.w.iter().zip(&b.w).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(
                diff <= 1e-2 * scale,
                "{scheme}: frame {k}: max |Δw| = {diff:.3e}, max |w| = {scale:.3e}"
            );
        }
    }
}
