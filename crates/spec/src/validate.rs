//! Semantic checks of one fully overlaid, swept manifest, and the
//! construction of its [`RunSpec`] with docs/model.md §4 defaults filled in.
//! Every check runs on every section present, used by the task or not, so a
//! bad value never hides in a section that happens to be ignored today.

use crate::manifest::{
    FigureKind, FigureSection, LinearSection, LinearTask, Manifest, ModeSet, NematicStart, PressureValue,
};
use crate::{ManifestError, RunSpec};
use linear::domain::Domain;
use linear::stability_map::{MapGrid, Modes};
use linear::{Geometry, Shell};
use model::{ModelParams, Pressure};
use std::path::Path;

struct Check<'a> {
    file: &'a Path,
}

impl Check<'_> {
    fn err(&self, key: &str, msg: impl Into<String>) -> ManifestError {
        ManifestError::invalid(self.file, key, msg)
    }

    fn finite(&self, key: &str, v: f64) -> Result<f64, ManifestError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.err(key, format!("expected a finite number, got {v}")))
        }
    }

    fn positive(&self, key: &str, v: f64) -> Result<f64, ManifestError> {
        if self.finite(key, v)? > 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("expected a positive number, got {v}")))
        }
    }

    fn non_negative(&self, key: &str, v: f64) -> Result<f64, ManifestError> {
        if self.finite(key, v)? >= 0.0 {
            Ok(v)
        } else {
            Err(self.err(key, format!("expected a number >= 0, got {v}")))
        }
    }

    /// `v` within `[lo, hi]`: the range the solver and the drawing are
    /// made for. Beyond it a finite value still breaks something — an
    /// `R = 1e308` gives an infinite circumference (and a kymograph axis
    /// plotters never finishes), a tolerance of `1e-320` a step that never
    /// advances — so it is refused here, before anything runs.
    fn within(&self, key: &str, v: f64, lo: f64, hi: f64, why: &str) -> Result<f64, ManifestError> {
        if (lo..=hi).contains(&self.finite(key, v)?) {
            Ok(v)
        } else {
            Err(self.err(key, format!("expected a value in [{lo:e}, {hi:e}] ({why}), got {v:e}")))
        }
    }

    fn count(&self, key: &str, v: i64, min: i64) -> Result<usize, ManifestError> {
        if v >= min {
            Ok(v as usize)
        } else if min == 1 {
            Err(self.err(key, format!("expected a positive integer, got {v}")))
        } else {
            Err(self.err(key, format!("expected an integer >= {min}, got {v}")))
        }
    }

    /// Intervals are whole numbers of steps, so that frame times are exact.
    fn multiple_of_dt(&self, key: &str, v: f64, dt: f64) -> Result<(), ManifestError> {
        let steps = (v / dt).round();
        if steps < 1.0 || (steps * dt - v).abs() > 1e-9 * v.abs() {
            return Err(self.err(
                key,
                format!(
                    "expected a whole multiple of time.dt = {dt}, got {v} ({} steps)",
                    v / dt
                ),
            ));
        }
        Ok(())
    }

    fn word<'w>(&self, key: &str, v: &'w str, allowed: &[&str]) -> Result<&'w str, ManifestError> {
        if allowed.contains(&v) {
            Ok(v)
        } else {
            let list: Vec<String> = allowed.iter().map(|a| format!("\"{a}\"")).collect();
            Err(self.err(key, format!("expected one of {}, got \"{v}\"", list.join(", "))))
        }
    }
}

/// Whether `s` can name a file: 1–100 characters of `[A-Za-z0-9._-]`, not
/// starting with `.` and without `..` (so no path can escape a directory).
pub(crate) fn is_file_name(s: &str) -> bool {
    let ok_chars = s.chars().all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c));
    !s.is_empty() && s.len() <= 100 && ok_chars && !s.starts_with('.') && !s.contains("..")
}

fn shown(s: &str) -> String {
    if s.chars().count() > 60 {
        format!("{:?}…", s.chars().take(60).collect::<String>())
    } else {
        format!("{s:?}")
    }
}

/// `[experiment] id`: it names files, so it must be a plain file name —
/// and without a dot: a figure's files are `<id><style>.<ext>` with styles
/// `""` and `".annotated"`, so ids `k1` and `k1.annotated` (or `k1.png`
/// beside `k1`) would name the same files and draw over each other.
pub(crate) fn check_id(file: &Path, id: &str) -> Result<(), ManifestError> {
    if !is_file_name(id) || id.contains('.') {
        return Err(ManifestError::invalid(
            file,
            "experiment.id",
            format!(
                "expected 1–100 characters from [A-Za-z0-9_-] (no '.': an id names `figures/<id>.png` and `figures/<id>.annotated.png`), got {}",
                shown(id)
            ),
        ));
    }
    Ok(())
}

/// A profile's name names a directory of figures (`figures/<profile>/`)
/// and plan files: the same rule as ids.
pub(crate) fn check_profile_name(file: &Path, name: &str) -> Result<(), ManifestError> {
    if !is_file_name(name) {
        return Err(ManifestError::invalid(
            file,
            format!("profiles.{}", name.chars().take(60).collect::<String>()),
            format!(
                "a profile name names a directory: expected 1–100 characters from [A-Za-z0-9._-], not starting with '.' and without '..' or '/', got {}",
                shown(name)
            ),
        ));
    }
    Ok(())
}

fn model_params(c: &Check, m: &Manifest) -> Result<ModelParams, ManifestError> {
    let s = &m.model;
    let d = ModelParams::default();
    let pos = |k: &str, v: Option<f64>, def: f64| c.positive(&format!("model.{k}"), v.unwrap_or(def));
    let nn = |k: &str, v: Option<f64>, def: f64| c.non_negative(&format!("model.{k}"), v.unwrap_or(def));
    let nu = c.finite("model.nu", s.nu.unwrap_or(d.nu))?;
    if !(nu > -1.0 && nu < 0.5) {
        return Err(c.err("model.nu", format!("the Poisson ratio must lie in (-1, 0.5), got {nu}")));
    }
    let pressure = match &s.pressure {
        None => d.pressure,
        Some(PressureValue::Number(p)) => Pressure::Value(c.finite("model.pressure", *p)?),
        Some(PressureValue::Word(w)) if w == "balanced" => Pressure::Balanced,
        Some(PressureValue::Word(w)) => {
            return Err(c.err(
                "model.pressure",
                format!("expected a number or \"balanced\", got \"{w}\""),
            ))
        }
    };
    // Magnitudes the model's scales are made for: the paper's are O(1)
    // (R = 100, ζ ~ 0.05); six decades either way leaves every product of
    // them (stiffnesses, rates, the circumference) far inside f64.
    let scale = |k: &str, v: f64| c.within(&format!("model.{k}"), v, 1e-6, 1e6, "a material or geometric scale");
    for (k, v) in [
        ("E", s.E.unwrap_or(d.E)),
        ("h", s.h.unwrap_or(d.h)),
        ("R", s.R.unwrap_or(d.R)),
        ("eta", s.eta.unwrap_or(d.eta)),
        ("gamma", s.gamma.unwrap_or(d.gamma)),
        ("Gamma", s.Gamma.unwrap_or(d.Gamma)),
    ] {
        c.positive(&format!("model.{k}"), v)?;
        scale(k, v)?;
    }
    for (k, v) in [
        ("L", s.L.unwrap_or(d.L)),
        ("A", s.A.unwrap_or(d.A)),
        ("zeta", s.zeta.unwrap_or(d.zeta)),
        ("lambda", s.lambda.unwrap_or(d.lambda)),
    ] {
        c.within(
            &format!("model.{k}"),
            v,
            -1e6,
            1e6,
            "a coupling of O(1) or less in the paper",
        )?;
    }
    if let Pressure::Value(p) = pressure {
        c.within("model.pressure", p, -1e6, 1e6, "a pressure of O(E h / R) or less")?;
    }
    Ok(ModelParams {
        E: pos("E", s.E, d.E)?,
        nu,
        h: pos("h", s.h, d.h)?,
        R: pos("R", s.R, d.R)?,
        L: nn("L", s.L, d.L)?,
        A: nn("A", s.A, d.A)?,
        eta: pos("eta", s.eta, d.eta)?,
        gamma: pos("gamma", s.gamma, d.gamma)?,
        Gamma: pos("Gamma", s.Gamma, d.Gamma)?,
        zeta: c.finite("model.zeta", s.zeta.unwrap_or(d.zeta))?,
        lambda: c.finite("model.lambda", s.lambda.unwrap_or(d.lambda))?,
        pressure,
    })
}

/// What `[initial]` says of the nematic.
struct Nematic {
    director_deg: f64,
    q0: f64,
    disorder: Option<model::initial::Disorder>,
}

/// `initial.nematic` with its companions: a uniform director (`director_deg`,
/// `q0 ≥ 0`), or a disordered start, which needs `disorder` and takes no
/// director.
fn nematic(c: &Check, i: &crate::manifest::InitialSection) -> Result<Nematic, ManifestError> {
    let director_deg = c.finite("initial.director_deg", i.director_deg.unwrap_or(0.0))?;
    let q0 = c.non_negative("initial.q0", i.q0.unwrap_or(std::f64::consts::FRAC_1_SQRT_2))?;
    match i.nematic.unwrap_or_default() {
        NematicStart::Ordered => {
            if i.disorder.is_some() {
                return Err(c.err(
                    "initial.disorder",
                    "only meaningful with initial.nematic = \"disordered\"",
                ));
            }
            Ok(Nematic {
                director_deg,
                q0,
                disorder: None,
            })
        }
        NematicStart::Disordered => {
            for (key, given) in [
                ("initial.director_deg", i.director_deg.is_some()),
                ("initial.q0", i.q0.is_some()),
            ] {
                if given {
                    return Err(c.err(key, "a disordered nematic has no uniform director; remove it"));
                }
            }
            let d = i.disorder.as_ref().ok_or_else(|| {
                c.err(
                    "initial.disorder",
                    "initial.nematic = \"disordered\" needs initial.disorder = { amplitude = …, seed = … }",
                )
            })?;
            Ok(Nematic {
                director_deg: 0.0,
                q0: 0.0,
                disorder: Some(model::initial::Disorder {
                    amplitude: c.positive("initial.disorder.amplitude", d.amplitude)?,
                    seed: d.seed,
                }),
            })
        }
    }
}

/// Checks `[grid]`, `[time]`, `[initial]`; returns `(lz, nematic)`.
fn check_run_sections(c: &Check, m: &Manifest) -> Result<(f64, Nematic), ManifestError> {
    let g = &m.grid;
    c.count("grid.nz", g.nz(), 4)?;
    c.count("grid.ns", g.ns(), 4)?;
    let lz = c.positive("grid.lz", g.lz())?;
    c.within(
        "grid.lz",
        lz,
        1e-6,
        1e7,
        "a length of the model's scales; the paper's is 614",
    )?;
    let t = &m.time;
    let schemes: Vec<&str> = solver::SCHEMES.iter().map(|s| s.name).collect();
    c.word("time.scheme", t.scheme(), &schemes)?;
    let dt = c.positive("time.dt", t.dt())?;
    let t_end = c.positive("time.t_end", t.t_end())?;
    let save_every = c.positive("time.save_every", t.save_every())?;
    c.within("time.dt", dt, 1e-9, 1e6, "a step the run can take")?;
    c.within("time.t_end", t_end, 1e-9, 1e10, "an end time the run can reach")?;
    if dt > t_end {
        return Err(c.err("time.dt", format!("the step {dt} exceeds t_end = {t_end}")));
    }
    let scheme = t.scheme();
    if let Some(tol) = t.tolerance {
        c.positive("time.tolerance", tol)?;
        // Below ~1e-12 the local error estimate is at the level of f64
        // rounding in the stage sums: the controller shrinks the step
        // without end instead of meeting it.
        c.within("time.tolerance", tol, 1e-12, 0.1, "a relative local error f64 can meet")?;
        // An f32 state is known to u·|y| (u = 6e-8): its rounding alone puts
        // ~u/tol into the error norm whatever the step, and RKC's stages
        // amplify it, so below ~1e-6 every attempt would be rejected and the
        // run never end (docs/solver.md, "Single precision").
        if solver::scheme::entry(scheme).is_some_and(|e| e.precision() == solver::scheme::Precision::F32) {
            c.within(
                "time.tolerance",
                tol,
                1e-6,
                0.1,
                "a relative local error an f32 state can meet",
            )?;
        }
        if !solver::scheme::entry(scheme).is_some_and(|e| e.adaptive) {
            return Err(c.err(
                "time.tolerance",
                format!(
                    "{scheme:?} has no error estimate; adaptive stepping needs one of {:?}",
                    solver::scheme::adaptive_names()
                ),
            ));
        }
        if let Some(m) = t.dt_max {
            c.positive("time.dt_max", m)?;
        }
        // Adaptive runs land on output times themselves: no multiples needed.
    } else {
        if t.dt_max.is_some() {
            return Err(c.err("time.dt_max", "only meaningful with time.tolerance (adaptive stepping)"));
        }
        c.multiple_of_dt("time.t_end", t_end, dt)?;
        if t_end / dt > 1e10 {
            return Err(c.err(
                "time.t_end",
                format!(
                    "t_end / dt = {:e} fixed steps; at most 1e10 (a paper run is 5e5)",
                    t_end / dt
                ),
            ));
        }
        c.multiple_of_dt("time.save_every", save_every, dt)?;
        if let Some(se) = t.series_every {
            c.multiple_of_dt("time.series_every", c.positive("time.series_every", se)?, dt)?;
        }
        if let Some(ce) = t.checkpoint_every {
            c.multiple_of_dt("time.checkpoint_every", c.positive("time.checkpoint_every", ce)?, dt)?;
        }
    }
    let i = &m.initial;
    let nematic = nematic(c, i)?;
    for (k, mode) in i.modes.iter().flatten().enumerate() {
        c.finite(&format!("initial.modes[{k}].amplitude"), mode.amplitude)?;
        c.finite(&format!("initial.modes[{k}].phase"), mode.phase)?;
    }
    if let Some(n) = &i.noise {
        c.non_negative("initial.noise.amplitude", n.amplitude)?;
    }
    Ok((lz, nematic))
}

fn linear_spec(c: &Check, m: &Manifest, l: &LinearSection) -> Result<RunSpec, ManifestError> {
    let params = model_params(c, m)?;
    let (lz, nematic) = check_run_sections(c, m)?;
    if nematic.disorder.is_some() {
        return Err(c.err(
            "initial.nematic",
            "linear theory is about a uniform director; a disordered start is for simulations",
        ));
    }
    let (director_deg, q0) = (nematic.director_deg, nematic.q0);
    if q0 == 0.0 {
        return Err(c.err("initial.q0", "linear theory needs an ordered state, q0 > 0"));
    }
    let task = l.task.ok_or_else(|| {
        c.err(
            "linear.task",
            "missing: expected \"stability-map\", \"spectrum\" or \"mode\"",
        )
    })?;
    let h_prime = linear_h_prime(c, m, l, &params)?;
    let geometry = l.geometry.unwrap_or(Geometry::Cylinder);
    let shell = Shell { h_prime, q0, geometry };
    let modes = match l.modes.unwrap_or_default() {
        ModeSet::Continuous => Modes::Continuous,
        ModeSet::Domain => Modes::Domain(Domain {
            lz_over_r: lz / params.R,
        }),
    };
    let zeta_max = c.positive("linear.zeta_max", l.zeta_max.unwrap_or(0.03))?;
    let zeta_count = c.count("linear.zeta_count", l.zeta_count.unwrap_or(120), 2)?;
    let psi_count = c.count("linear.psi_count", l.psi_count.unwrap_or(360), 8)?;
    let phi_count = c.count("linear.phi_count", l.phi_count.unwrap_or(721), 3)?;
    // σ and φ of every map cell, f64 each.
    check_memory(
        c,
        "linear.zeta_count",
        &format!("a map of linear.psi_count × linear.zeta_count = {psi_count} × {zeta_count} cells"),
        (psi_count as u64).saturating_mul(zeta_count as u64).saturating_mul(16),
    )?;
    check_memory(
        c,
        "linear.phi_count",
        &format!("a spectrum of {phi_count} samples"),
        (phi_count as u64).saturating_mul(16),
    )?;
    if task != LinearTask::Mode {
        for (k, given) in [
            ("linear.alpha_prime", l.alpha_prime.is_some()),
            ("linear.n", l.n.is_some()),
        ] {
            if given {
                return Err(c.err(k, "only meaningful with linear.task = \"mode\""));
            }
        }
    }
    match task {
        LinearTask::Mode => linear_mode(c, l, shell, params.zeta_over_e(), director_deg),
        LinearTask::StabilityMap => {
            let Some(activity) = l.activity else {
                return Err(c.err(
                    "linear.activity",
                    "missing: a stability map needs \"extensile\" or \"contractile\"",
                ));
            };
            Ok(RunSpec::LinearStabilityMap {
                shell,
                activity,
                modes,
                grid: MapGrid {
                    psi_count,
                    zeta_max,
                    zeta_count,
                },
            })
        }
        LinearTask::Spectrum => {
            if modes != Modes::Continuous {
                return Err(c.err(
                    "linear.modes",
                    "the spectrum task samples the continuum; expected \"continuous\"",
                ));
            }
            if geometry != Geometry::Cylinder {
                return Err(c.err(
                    "linear.geometry",
                    "σ(k*, φ) needs k* = cos φ / h'^¼, which exists on the cylinder only; expected \"cylinder\"",
                ));
            }
            Ok(RunSpec::LinearSpectrum {
                shell,
                zeta: params.zeta_over_e(),
                psi_deg: director_deg,
                phi_count,
            })
        }
    }
}

/// `h' = h/(R√(12(1 − ν²)))` given directly (`linear.h_prime`) or through
/// `model.h`, `model.R`, `model.nu`, never both.
fn linear_h_prime(c: &Check, m: &Manifest, l: &LinearSection, params: &ModelParams) -> Result<f64, ManifestError> {
    match l.h_prime {
        Some(h) => {
            for (k, given) in [("h", m.model.h), ("R", m.model.R), ("nu", m.model.nu)] {
                if given.is_some() {
                    return Err(c.err("linear.h_prime", format!("conflicts with model.{k}: give h' directly or through model.h, model.R and model.nu, not both")));
                }
            }
            c.positive("linear.h_prime", h)
        }
        None => Ok(params.h_prime()),
    }
}

/// One Fourier mode `(α', n)` of Fig. 1a–c.
fn linear_mode(c: &Check, l: &LinearSection, shell: Shell, zeta: f64, psi_deg: f64) -> Result<RunSpec, ManifestError> {
    let alpha_prime = l
        .alpha_prime
        .ok_or_else(|| c.err("linear.alpha_prime", "missing: a mode needs α' = αR ≥ 0"))?;
    c.finite("linear.alpha_prime", alpha_prime)?;
    if alpha_prime < 0.0 {
        return Err(c.err(
            "linear.alpha_prime",
            format!("expected α' ≥ 0 (n carries the sign), got {alpha_prime}"),
        ));
    }
    let n =
        l.n.ok_or_else(|| c.err("linear.n", "missing: a mode needs an integer n"))?;
    if alpha_prime == 0.0 && n == 0 {
        return Err(c.err("linear.n", "α' = n = 0 is the uniform state, not a mode"));
    }
    Ok(RunSpec::LinearMode {
        shell,
        zeta,
        psi_deg,
        alpha_prime,
        n,
    })
}

/// Working memory of a simulation per grid point: the state, the next
/// state and the rates (5 fields of f64 each), and `fd2-rkc2`'s five more
/// state-sized buffers, ~10 × 40 bytes.
pub(crate) const SIMULATION_BYTES_PER_POINT: u64 = 400;

/// This machine's memory (`MemTotal` of /proc/meminfo), if known.
pub(crate) fn machine_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb: u64 = text
        .lines()
        .find(|l| l.starts_with("MemTotal:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb * 1024)
}

fn human_bytes(b: u64) -> String {
    let units = ["B", "KB", "MB", "GB", "TB", "PB"];
    let mut v = b as f64;
    let mut k = 0;
    while v >= 1000.0 && k + 1 < units.len() {
        v /= 1000.0;
        k += 1;
    }
    format!("{v:.1} {}", units[k])
}

/// Refuses work whose memory cannot fit in this machine's, before anything is allocated.
fn check_memory(c: &Check, keys: &str, what: &str, bytes: u64) -> Result<(), ManifestError> {
    match machine_memory() {
        Some(have) if bytes > have => Err(c.err(
            keys,
            format!(
                "{what} needs about {} of memory; this machine has {}",
                human_bytes(bytes),
                human_bytes(have)
            ),
        )),
        _ => Ok(()),
    }
}

fn simulation_spec(c: &Check, m: &Manifest) -> Result<RunSpec, ManifestError> {
    let model = model_params(c, m)?;
    let (lz, nematic) = check_run_sections(c, m)?;
    let (g, t, i) = (&m.grid, &m.time, &m.initial);
    let dt = t.dt();
    let (nz, ns) = (g.nz() as u64, g.ns() as u64);
    check_memory(
        c,
        "grid.nz",
        &format!("a simulation of grid.nz × grid.ns = {nz} × {ns} points"),
        nz.saturating_mul(ns).saturating_mul(SIMULATION_BYTES_PER_POINT),
    )?;
    let grid = model::Grid::new(nz as usize, ns as usize, lz, model.R);
    let initial = model::initial::Initial {
        director_deg: nematic.director_deg,
        q0: nematic.q0,
        disorder: nematic.disorder,
        modes: i
            .modes
            .iter()
            .flatten()
            .map(|md| model::initial::Mode {
                field: md.field.as_str().to_string(),
                amplitude: md.amplitude,
                m: md.m,
                n: md.n,
                phase: md.phase,
            })
            .collect(),
        noise: i.noise.as_ref().map(|n| model::initial::Noise {
            fields: n.fields.iter().map(|f| f.as_str().to_string()).collect(),
            amplitude: n.amplitude,
            seed: n.seed,
        }),
    };
    let sim = solver::SimSpec {
        model,
        grid,
        time: solver::TimeSpec {
            scheme: t.scheme().to_string(),
            dt,
            t_end: t.t_end(),
            save_every: t.save_every(),
            series_every: t.series_every(),
            tolerance: t.tolerance,
            dt_max: t.dt_max,
        },
        initial,
    };
    Ok(RunSpec::Simulation { sim: Box::new(sim) })
}

/// `time.checkpoint_every` in steps of a simulation: how a run is carried
/// out, not what it computes, so it is outside the run spec and its hash.
pub(crate) fn checkpoint_every_steps(m: &Manifest) -> Option<u64> {
    let t = &m.time;
    m.linear
        .is_none()
        .then(|| t.checkpoint_every.map(|ce| solver::run::steps_of(ce, t.dt())))
        .flatten()
}

/// Builds the run spec of one point: a linear-stability result when the
/// manifest has a `[linear]` section, else a simulation.
pub(crate) fn run_spec(file: &Path, m: &Manifest) -> Result<RunSpec, ManifestError> {
    let c = Check { file };
    check_id(file, &m.experiment.id)?;
    match &m.linear {
        Some(l) => linear_spec(&c, m, l),
        None => simulation_spec(&c, m),
    }
}

fn check_color(c: &Check, key: &str, v: &Option<String>) -> Result<(), ManifestError> {
    if let Some(s) = v {
        let ok = s.len() == 7 && s.starts_with('#') && s[1..].chars().all(|ch| ch.is_ascii_hexdigit());
        if !ok {
            return Err(c.err(key, format!("expected a colour \"#rrggbb\", got {s:?}")));
        }
    }
    Ok(())
}

/// Checks `[figure]` against what the points are.
pub(crate) fn check_figure(file: &Path, f: &FigureSection, specs: &[&RunSpec]) -> Result<(), ManifestError> {
    let c = Check { file };
    for (k, v) in [("figure.width", f.width), ("figure.height", f.height)] {
        if let Some(px) = v {
            if !(200..=8000).contains(&px) {
                return Err(c.err(k, format!("expected a size in pixels between 200 and 8000, got {px}")));
            }
        }
    }
    check_color(&c, "figure.stable_color", &f.stable_color)?;
    check_color(&c, "figure.unstable_color", &f.unstable_color)?;
    if let Some(e) = f.exaggeration {
        if !(e > 0.0 && e <= 0.5) {
            return Err(c.err(
                "figure.exaggeration",
                format!("expected a fraction of R in (0, 0.5], got {e}"),
            ));
        }
    }
    if f.simulations.is_some() && f.kind != FigureKind::PolarStabilityMap {
        return Err(c.err(
            "figure.simulations",
            "only a polar-stability-map draws simulation markers",
        ));
    }
    check_markers(&c, f)?;
    check_kind_draws(&c, f.kind, specs)
}

/// `figure.markers`: each with the coordinates its figure kind plots (ψ on
/// a map, λ on a state diagram), and the paper's state only on a diagram.
fn check_markers(c: &Check, f: &FigureSection) -> Result<(), ManifestError> {
    for (i, mk) in f.markers.iter().enumerate() {
        c.finite(&format!("figure.markers[{i}].zeta"), mk.zeta)?;
        let (needed, other) = match f.kind {
            FigureKind::StateDiagram => (("lambda", mk.lambda), ("psi_deg", mk.psi_deg)),
            _ => (("psi_deg", mk.psi_deg), ("lambda", mk.lambda)),
        };
        match needed.1 {
            Some(v) => c.finite(&format!("figure.markers[{i}].{}", needed.0), v).map(|_| ())?,
            None => {
                return Err(c.err(
                    &format!("figure.markers[{i}].{}", needed.0),
                    "missing: a marker on this figure kind needs it",
                ))
            }
        }
        if other.1.is_some() {
            return Err(c.err(
                &format!("figure.markers[{i}].{}", other.0),
                "not a coordinate of this figure kind",
            ));
        }
        if let Some(state) = &mk.paper {
            if f.kind != FigureKind::StateDiagram {
                return Err(c.err(
                    &format!("figure.markers[{i}].paper"),
                    "only a state diagram compares a point with the paper's state",
                ));
            }
            let names: Vec<&str> = analysis::classify::State::ALL.iter().map(|s| s.name()).collect();
            c.word(&format!("figure.markers[{i}].paper"), state, &names)?;
        }
    }
    Ok(())
}

/// The figure kind against what the manifest resolves to: how many points
/// of which kind it draws.
fn check_kind_draws(c: &Check, kind: FigureKind, specs: &[&RunSpec]) -> Result<(), ManifestError> {
    match kind {
        FigureKind::PolarStabilityMap => {
            if specs.len() != 1 || !matches!(specs[0], RunSpec::LinearStabilityMap { .. }) {
                return Err(c.err("figure.kind", format!("\"polar-stability-map\" draws one linear stability-map result; this manifest resolves to {} point(s) of kind {}", specs.len(), specs.first().map_or("none", |s| s.kind()))));
            }
        }
        FigureKind::ModeRender => {
            if specs.len() != 1 || !matches!(specs[0], RunSpec::LinearMode { .. }) {
                return Err(c.err("figure.kind", format!("\"mode-render\" draws one linear mode (linear.task = \"mode\"); this manifest resolves to {} point(s)", specs.len())));
            }
        }
        FigureKind::Kymograph => {
            // One row of kymographs per run, at most four rows.
            if specs.is_empty() || specs.len() > 4 || specs.iter().any(|s| !matches!(s, RunSpec::Simulation { .. })) {
                return Err(c.err(
                    "figure.kind",
                    format!(
                        "\"kymograph\" draws one to four simulations (a row each); this manifest resolves to {} point(s) of kind {}",
                        specs.len(),
                        specs.first().map_or("none", |s| s.kind())
                    ),
                ));
            }
        }
        FigureKind::SurfaceRender | FigureKind::OrientationSeries => {
            if specs.len() != 1 || !matches!(specs[0], RunSpec::Simulation { .. }) {
                return Err(c.err(
                    "figure.kind",
                    format!(
                        "this figure kind draws one simulation; this manifest resolves to {} point(s)",
                        specs.len()
                    ),
                ));
            }
        }
        FigureKind::StateDiagram => {
            if specs.len() < 2 || specs.iter().any(|s| !matches!(s, RunSpec::Simulation { .. })) {
                return Err(c.err(
                    "figure.kind",
                    format!(
                        "\"state-diagram\" draws a sweep of simulations; this manifest resolves to {} point(s)",
                        specs.len()
                    ),
                ));
            }
        }
        FigureKind::GrowthSpectra => {
            if specs.is_empty() || specs.len() > 8 || specs.iter().any(|s| !matches!(s, RunSpec::LinearSpectrum { .. }))
            {
                return Err(c.err("figure.kind", format!("\"growth-spectra\" draws 1 to 8 linear spectrum results; this manifest resolves to {} point(s)", specs.len())));
            }
        }
    }
    Ok(())
}
