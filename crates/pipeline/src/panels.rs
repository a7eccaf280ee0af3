//! The nonlinear panels' drawings: Fig. 1a–c mode renders,
//! Fig. 1d/1e simulation markers, Fig. 2a surface, 2b orientation series,
//! 2c state diagram, 2d kymograph — each built from stored results and the
//! classifier's reading of them, so a figure never claims a state the
//! classifier did not find.

use crate::analyse::{analyse, diamonds_since, orientation_lines, series, timeline};
use crate::resolved::Resolved;
use analysis::classify::{LineKind, State};
use analysis::kymograph::Kymograph;
use analysis::orientation::{nematic_difference, wrap_half_turn};
use anyhow::{bail, Result};
use figures::colormap::cyclic_half_turn;
use figures::cylinder::CylinderRender;
use figures::heatmap::{HeatPanel, Heatmap};
use figures::polar_map::SimulationMarker;
use figures::series::{Curve, Mark, TimeSeries};
use figures::state_diagram::{StateCell, StateDiagram};
use figures::style::sci;
use figures::style::{DEFORMATION_ORANGE, NEMATIC_GREEN};
use linear::domain::Domain;
use linear::{Activity, Shell};
use spec::{FigureSection, RunSpec};
use std::f64::consts::PI;
use store::Store;

const DEFAULT_EXAGGERATION: f64 = 0.12;

fn one_simulation(r: &Resolved) -> Result<(&solver::SimSpec, &str)> {
    match &r.points[..] {
        [p] => match &p.spec {
            RunSpec::Simulation { sim, .. } => Ok((sim, &p.hash)),
            _ => bail!("{}: this figure draws one simulation", r.experiment.id),
        },
        _ => bail!("{}: this figure draws one simulation", r.experiment.id),
    }
}

/// `n`-fold subsampling so that at most `max` samples remain.
fn stride(n: usize, max: usize) -> usize {
    n.div_ceil(max).max(1)
}

/// Fig. 1a–c: the mode `cos(α' z/R + n θ)` on a cylinder `2π R` long, the
/// director uniform at `ψ`.
pub(crate) fn mode_render(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<CylinderRender> {
    let Some((
        RunSpec::LinearMode {
            shell,
            zeta,
            psi_deg,
            alpha_prime,
            n,
        },
        hash,
    )) = r.points.first().map(|p| (&p.spec, &p.hash))
    else {
        bail!("{}: a mode render draws one linear mode", r.experiment.id)
    };
    let res = store.open_result(hash)?;
    let eps = fig.exaggeration.unwrap_or(DEFAULT_EXAGGERATION);
    let length = 2.0 * PI;
    // At least 16 samples per wavelength along each direction (twice what
    // a smooth render needs), and never fewer than the old 96 × 144.
    let (nz, ns) = (
        ((16.0 * alpha_prime.abs()).ceil() as usize).max(192),
        (16 * n.unsigned_abs() as usize).max(288),
    );
    let mut w = vec![0.0; nz * ns];
    for i in 0..nz {
        for j in 0..ns {
            let z = length * (i as f64 + 0.5) / nz as f64;
            let theta = 2.0 * PI * (j as f64 + 0.5) / ns as f64;
            w[i * ns + j] = (alpha_prime * z + *n as f64 * theta).cos();
        }
    }
    let mode = results::linear::LinearMode::read(&res)?;
    let (sigma, zc) = (mode.sigma, mode.zeta_c_of_mode);
    Ok(CylinderRender {
        title: title.to_string(),
        notes: vec![
            format!(
                "mode α′ = αR = {alpha_prime}, n = {n} (wavevector angle φ = {:.0}°); director ψ = {psi_deg}° (glyphs)",
                mode.phi.to_degrees()
            ),
            format!(
                "eq. (11) at ζ = {zeta}: σ = {sigma:.4} ({}); this mode's onset ζ_{{c}} = {zc:.4}; h′ = {}, q₀ = {}",
                if sigma > 0.0 { "unstable" } else { "stable" },
                sci(shell.h_prime),
                shell.q0
            ),
            format!("radial displacement exaggerated: amplitude drawn as {eps} R; axial length shown 2πR"),
        ],
        width: fig.width.unwrap_or(1400),
        height: fig.height.unwrap_or(900),
        nz,
        ns,
        length,
        displacement: w.iter().map(|v| eps * v).collect(),
        colour: w,
        colour_label: "w / amplitude (inward +)".into(),
        director: vec![psi_deg.to_radians(); nz * ns],
        glyph_every: (nz / 12, ns / 18),
        glyph_length: 0.22,
    })
}

/// Parameters and start of a run, for the notes under a Fig. 2 panel.
pub fn run_line(sim: &solver::SimSpec, profile: &str) -> String {
    run_text(sim, profile, true)
}

/// [`run_line`], optionally without the seed (for an ensemble).
fn run_text(sim: &solver::SimSpec, profile: &str, with_seed: bool) -> String {
    let g = sim.grid;
    let seed = |s: u64| {
        if with_seed {
            format!(", seed {s}")
        } else {
            String::new()
        }
    };
    let start = match &sim.initial.disorder {
        Some(d) => format!("disordered start (q1, q2 in ±{}{})", d.amplitude, seed(d.seed)),
        None => format!("director {}°", sim.initial.director_deg),
    };
    format!(
        "ζ = {}, λ = {}, p = {}; {start}; grid {} × {}, Lz = {}, R = {}; {} to t = {}; profile {profile}",
        signed(sim.model.zeta),
        signed(sim.model.lambda),
        pressure_text(sim),
        g.nz,
        g.ns,
        g.lz,
        g.radius,
        sim.time.scheme,
        sim.time.t_end
    )
}

/// A number with a proper minus sign.
fn signed(x: f64) -> String {
    format!("{x}").replace('-', "−")
}

/// Fig. 2a: the final frame on the cylinder, `w − ⟨w⟩` exaggerated, with
/// the pattern's peaks and when the diamonds formed.
pub(crate) fn surface_render(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<CylinderRender> {
    let (sim, hash) = one_simulation(r)?;
    let res = store.open_result(hash)?;
    let a = analyse(&res)?;
    let g = sim.grid;
    let run = results::simulation::Run::open(&res)?;
    let (w, q1, q2) = (
        run.frame(model::Field::W, -1)?,
        run.frame(model::Field::Q1, -1)?,
        run.frame(model::Field::Q2, -1)?,
    );
    // Every grid point: the renderer shades per pixel, so the paper grid's
    // stripes (≈ 20 points per wavelength) are all resolved.
    let (si, sj) = (1, 1);
    let (nz, ns) = (g.nz, g.ns);
    let mean = w.iter().sum::<f64>() / w.len() as f64;
    let mut colour = Vec::with_capacity(nz * ns);
    let mut director = Vec::with_capacity(nz * ns);
    for i in 0..nz {
        for j in 0..ns {
            let at = i * si * g.ns + j * sj;
            colour.push(w[at] - mean);
            director.push(0.5 * q2[at].atan2(q1[at]));
        }
    }
    let amp = colour.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
    let eps = fig.exaggeration.unwrap_or(DEFAULT_EXAGGERATION);
    let c = &a.classification;
    let frames = run.times().len();
    let tl = timeline(&res, frames.div_ceil(25).max(1))?;
    let peaks = match (a.pattern.primary, a.pattern.partner) {
        (Some(p), Some(q)) => format!(
            "mirror modes φ = {:+.1}° (λ = {:.1}) and {:+.1}° (λ = {:.1}){}",
            p.phi.to_degrees(),
            p.wavelength,
            q.phi.to_degrees(),
            q.wavelength,
            c.local.map_or(String::new(), |l| format!(
                "; windows of 3.5 wavelengths holding both: {:.0} % of the pair's power",
                100.0 * l.two_mode_fraction
            ))
        ),
        (Some(p), None) => format!(
            "one mode φ = {:+.1}° (λ = {:.1}, {:.0} % of the band's variance)",
            p.phi.to_degrees(),
            p.wavelength,
            100.0 * p.weight
        ),
        _ => "flat".into(),
    };
    let onset = match diamonds_since(&tl) {
        Some(t) => format!("diamonds in every frame checked since t = {t}"),
        None => "no diamonds at the end".into(),
    };
    Ok(CylinderRender {
        title: title.to_string(),
        notes: vec![
            format!("t = {}: {} ({})", a.t_end, c.state.name(), c.reason),
            format!("{peaks}; {onset}"),
            run_line(sim, &r.experiment.profile),
            format!(
                "w − ⟨w⟩ (⟨w⟩ = {mean:.3}) exaggerated: max |w − ⟨w⟩| = {amp:.3} drawn as {eps} R; glyphs: director (A = {:.2})",
                c.uniformity_final
            ),
        ],
        width: fig.width.unwrap_or(1600),
        height: fig.height.unwrap_or(1000),
        nz,
        ns,
        length: g.lz / g.radius,
        displacement: colour.iter().map(|v| eps * v / amp).collect(),
        colour,
        colour_label: "w − ⟨w⟩ (inward +)".into(),
        director,
        glyph_every: (stride(nz, 24), stride(ns, 36)),
        glyph_length: 0.6 * (g.lz / g.radius / 24.0).min(2.0 * PI / 36.0),
    })
}

pub(crate) fn pressure_text(sim: &solver::SimSpec) -> String {
    match sim.model.pressure {
        model::Pressure::Balanced => "balanced".into(),
        model::Pressure::Value(p) => signed(p),
    }
}

/// Fig. 2b: `ψ̄(t)` and `φ̄(t)` (green circles, orange triangles), with
/// period and lag. Both angles are known modulo 180°; each curve is drawn
/// continuous ([`analysis::orientation::continuous_half_turns`]) rather
/// than wrapped into one fixed window, because the paper's oscillation
/// swings `ψ̄` about 0° and `φ̄` about 90°: any shared window cuts one of
/// them, and a cut draws a stray point at the opposite edge.
pub(crate) fn orientation_series(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<TimeSeries> {
    let (sim, hash) = one_simulation(r)?;
    let res = store.open_result(hash)?;
    let s = series(&res)?;
    let a = analyse(&res)?;
    let c = &a.classification;
    // At most ~450 markers per curve: one every `k` rows.
    let k = stride(s.t.len(), 450);
    let deg = |v: &[f64]| -> Vec<(f64, f64)> {
        let drawn = analysis::orientation::continuous_half_turns(v, 1.5 * std::f64::consts::PI);
        s.t.iter()
            .zip(drawn)
            .step_by(k)
            .map(|(t, a)| (*t, a.to_degrees()))
            .collect()
    };
    let (psi, phi) = (deg(&s.psi_mean), deg(&s.phi_w));
    let measured = match (c.state, c.oscillation, c.lag, c.rotation) {
        (State::Oscillating, Some(o), Some(l), _) => format!(
            "oscillating about {:+.1}°: period {:.0}, amplitude {:.1}°, ⟨φ⟩ lags ⟨ψ⟩ by {l:.0} ({:.0}° of phase), {} whole cycles",
            wrap_half_turn(o.mean).to_degrees(),
            o.period,
            o.amplitude.to_degrees(),
            360.0 * l / o.period,
            o.cycles
        ),
        (State::Rotating, _, _, Some(rot)) => format!(
            "rotating: ⟨ψ⟩ {:+.1}° per 10⁴ (half-turn {:.0}), ⟨φ⟩ {:+.1}° per 10⁴{}",
            rot.rate.to_degrees() * 1e4,
            rot.half_turn_period,
            rot.phi_rate.to_degrees() * 1e4,
            rot.lag.map_or(String::new(), |l| format!(", ⟨φ⟩'s jerks {l:+.0} after ⟨ψ⟩'s"))
        ),
        _ => format!("no oscillation found: {} ({})", c.state.name(), c.reason),
    };
    let left = s
        .psi_mean
        .iter()
        .position(|p| nematic_difference(*p, s.psi_mean[0]).abs() > 5f64.to_radians())
        .map_or("⟨ψ⟩ never leaves its start by 5°".into(), |i| {
            format!("⟨ψ⟩ leaves its start by 5° at t = {}", s.t[i])
        });
    Ok(TimeSeries {
        title: title.to_string(),
        x_label: TIME_LABEL.into(),
        y_label: "angle (degrees, mod 180)".into(),
        notes: vec![
            measured,
            format!("{left}; A = {:.2} at the end", c.uniformity_final),
            run_line(sim, &r.experiment.profile),
            "⟨φ⟩: principal axis of the structure tensor ⟨∇w ∇wᵀ⟩ (the wavevector angle of stripes); each curve drawn continuous, moved by whole half-turns to a mean in (−90°, 90°]".into(),
        ],
        width: fig.width.unwrap_or(1500),
        height: fig.height.unwrap_or(900),
        curves: vec![
            Curve {
                label: "⟨ψ⟩ nematic, ½ atan2(⟨q2⟩, ⟨q1⟩)".into(),
                points: psi.clone(),
                mark: Mark::Circles,
                colour: Some(NEMATIC_GREEN),
            },
            Curve {
                label: "⟨φ⟩ deformation".into(),
                points: phi.clone(),
                mark: Mark::Triangles,
                colour: Some(DEFORMATION_ORANGE),
            },
        ],
        y_range: Some(half_turn_axis(psi.iter().chain(&phi).map(|p| p.1))),
    })
}

/// A y axis in whole 45° steps that holds every drawn angle (degrees), at
/// least −90…90.
fn half_turn_axis(values: impl Iterator<Item = f64>) -> (f64, f64, Vec<f64>) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((-90.0f64, 90.0f64), |(l, h), v| (l.min(v), h.max(v)));
    let (lo, hi) = ((lo / 45.0).floor() * 45.0, (hi / 45.0).ceil() * 45.0);
    let ticks = (0..=((hi - lo) / 45.0).round() as usize)
        .map(|k| lo + 45.0 * k as f64)
        .collect();
    (lo, hi, ticks)
}

/// One kymograph panel: `ψ` along a line, at most 300 × 400 cells.
fn kymograph_panel(k: &Kymograph, t0: f64, dt: f64, scale: f64, x_label: &str, subtitle: String) -> HeatPanel {
    let (nt, n) = (k.nt(), k.n);
    let (st, sx) = (stride(nt, 300), stride(n, 400));
    let (rows, cols) = (nt / st, n / sx);
    let mut values = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            values.push(k.values[i * st * n + j * sx].to_degrees());
        }
    }
    let dx = k.length / n as f64;
    HeatPanel {
        subtitle,
        x_label: x_label.into(),
        x_edges: (0..=cols).map(|j| (j * sx) as f64 * dx / scale).collect(),
        y_edges: (0..=rows).map(|i| t0 + (i * st) as f64 * dt - 0.5 * dt).collect(),
        values,
    }
}

fn wave_text(c: &analysis::classify::Classification, line: LineKind) -> String {
    match c.waves.iter().find(|w| w.line == line) {
        Some(w) => {
            let v = w.wave;
            format!(
                "{}: mode {:+} (wavelength {:.0}) c = {}, moved {:.1} wavelengths{}",
                line.name(),
                v.dominant.mode,
                v.wavelength,
                sci(v.speed()),
                v.dominant.travelled_wavelengths,
                if v.travelling {
                    ""
                } else {
                    " (±m move oppositely: a standing modulation)"
                }
            )
        }
        None => format!("{}: no mode", line.name()),
    }
}

/// Every point of a sweep (or the one point) as a simulation with its hash.
fn simulations(r: &Resolved) -> Result<Vec<(&solver::SimSpec, &str)>> {
    r.points
        .iter()
        .map(|p| match &p.spec {
            RunSpec::Simulation { sim, .. } => Ok((&**sim, p.hash.as_str())),
            _ => bail!("{}: this figure draws simulations", r.experiment.id),
        })
        .collect()
}

/// The classification of a run as the diagrams name it, with the 2-D
/// reading of its director's strongest long wave.
fn state_with_wave(c: &analysis::classify::Classification) -> String {
    let cat = analysis::states::Category::of(c).info().name;
    match c.plane_wave {
        Some(p) => format!(
            "{cat}; strongest long wave {} ({}, {:.0} % of the non-uniform power)",
            p.describe(),
            p.motion(),
            100.0 * p.coherence
        ),
        None => cat.to_string(),
    }
}

/// Fig. 2d: for each run, the director angle along `z` (line `s = 0`) and
/// along `s` (line `z = 0`) against `t̃ = tAΓ`, one row per run: the paper's
/// point, and the nearest point where the full-length ensemble gives a wave
/// along the axis. The notes give each run's classification, wavevector and
/// speed from the 2-D mode reading.
pub fn kymograph(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<Heatmap> {
    let runs = simulations(r)?;
    let several = runs.len() > 1;
    let mut panels = vec![];
    let mut notes = vec![];
    for (i, (sim, hash)) in runs.iter().enumerate() {
        let res = store.open_result(hash)?;
        let s = series(&res)?;
        let a = analyse(&res)?;
        let at = sim.model.A * sim.model.Gamma;
        let dt = if s.t.len() > 1 { s.t[1] - s.t[0] } else { 1.0 };
        let c = &a.classification;
        let rr = sim.grid.radius;
        // In thousands of the paper's time unit, so the ticks stay short.
        let at = at / 1e3;
        let scaled = |k: Kymograph| Kymograph {
            t: k.t.iter().map(|t| t * at).collect(),
            ..k
        };
        let kz = scaled(orientation_lines(&res, &s, "s0", true)?);
        let ks = scaled(orientation_lines(&res, &s, "z0", false)?);
        let t0 = kz.t[0];
        let who = if several {
            format!(
                "{} (ζ = {}, λ = {})",
                r.points[i].label.clone(),
                signed(sim.model.zeta),
                signed(sim.model.lambda)
            )
        } else {
            String::new()
        };
        // The subtitles carry the run and its state, so the paper style
        // (which has no notes) still names what each row shows.
        let (left, right) = if several {
            let cat = analysis::states::Category::of(c);
            let speed = match c.plane_wave {
                Some(p) if cat.is_state(State::TravellingWave) => format!(", c = {:+.3}", p.speed()),
                _ => String::new(),
            };
            (
                format!("{}, ζ = {}", r.points[i].label.clone(), signed(sim.model.zeta)),
                format!("{}{speed}", cat.info().name),
            )
        } else {
            ("ψ along z".to_string(), "ψ along s".to_string())
        };
        panels.push(kymograph_panel(&kz, t0, dt * at, rr, "z / R (line s = 0)", left));
        panels.push(kymograph_panel(&ks, t0, dt * at, rr, "s / R (line z = 0)", right));
        let lines = format!(
            "lines, last half — {}; {}",
            wave_text(c, LineKind::DirectorAlongZ),
            wave_text(c, LineKind::DirectorAlongS)
        );
        if several {
            notes.push(format!("{who}: {}", state_with_wave(c)));
        } else {
            notes.push(format!("{} ({})", state_with_wave(c), c.reason));
            notes.push(lines);
        }
    }
    let (first, _) = runs
        .first()
        .ok_or_else(|| anyhow::anyhow!("{}: no runs", r.experiment.id))?;
    notes.push(if several {
        let ends: Vec<String> = runs
            .iter()
            .enumerate()
            .map(|(i, (sim, _))| format!("{} to t = {}", r.points[i].label.clone(), sim.time.t_end))
            .collect();
        format!(
            "{}; {}",
            run_text(first, &r.experiment.profile, true)
                .split_once("; ")
                .map_or(String::new(), |(_, rest)| rest.to_string())
                .replace(&format!(" to t = {}", first.time.t_end), ""),
            ends.join(", ")
        )
    } else {
        run_line(first, &r.experiment.profile)
    });
    Ok(Heatmap {
        title: title.to_string(),
        y_label: "tAΓ / 10³".into(),
        colour_label: "ψ (degrees, cyclic)".into(),
        notes,
        width: fig.width.unwrap_or(1600),
        height: fig.height.unwrap_or(if several { 1700 } else { 1200 }),
        panels,
        columns: 2,
        range: (-90.0, 90.0),
        ticks: vec![-90.0, -45.0, 0.0, 45.0, 90.0],
        map: |d| cyclic_half_turn(d.to_radians()),
    })
}

/// The dimensionless time of the paper's figures (its t̃ = tAΓ), written
/// as the product: a combining tilde does not render reliably in the figure
/// fonts.
pub(crate) const TIME_LABEL: &str = "tAΓ";

/// The diagrams' categories, from the one table of states
/// ([`analysis::states::CATEGORIES`]): name, mark and colour.
fn categories() -> Vec<figures::state_diagram::StateCategory> {
    analysis::states::CATEGORIES
        .iter()
        .map(|c| figures::state_diagram::StateCategory {
            name: c.name.to_string(),
            mark: c.mark.to_string(),
            colour: analysis::states::rgb(c.colour),
        })
        .collect()
}

/// Fig. 2c: the runs of a `(λ, ζ)` sweep (several seeds per point), each
/// cell split by the fraction of its runs in each state; the paper's named
/// points ringed, with what the paper shows there against what the runs do.
pub fn state_diagram(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<StateDiagram> {
    let cats = categories();
    let mut cells: Vec<StateCell> = vec![];
    let mut sim0 = None;
    let mut ends: Vec<f64> = vec![];
    for p in &r.points {
        let h = &p.hash;
        let RunSpec::Simulation { sim, .. } = &p.spec else {
            bail!("{}: a state diagram draws simulations", r.experiment.id)
        };
        sim0.get_or_insert(sim);
        if !ends.contains(&sim.time.t_end) {
            ends.push(sim.time.t_end);
        }
        let a = analyse(&store.open_result(h)?)?;
        // The cell's place from the result's own parameters (the hashed
        // resolved spec it carries), not from today's reading of the manifest.
        let (x, y) = (a.model.lambda_over_e(), a.model.zeta_over_e());
        let k = match cells
            .iter()
            .position(|c| (c.x - x).abs() < 1e-12 && (c.y - y).abs() < 1e-12)
        {
            Some(k) => k,
            None => {
                cells.push(StateCell {
                    x,
                    y,
                    counts: vec![0; cats.len()],
                    name: None,
                });
                cells.len() - 1
            }
        };
        cells[k].counts[analysis::states::Category::of(&a.classification).index()] += 1;
    }
    let comparisons: Vec<String> = fig
        .markers
        .iter()
        .filter_map(|m| m.lambda.map(|l| name_and_compare(&mut cells, m, l)))
        .collect();
    let sim0 = sim0.ok_or_else(|| anyhow::anyhow!("{}: no runs", r.experiment.id))?;
    let seeds = r.points.len() / cells.len().max(1);
    let mut notes = vec![
        format!(
            "{} cells × {seeds} {} (seeds); {}",
            cells.len(),
            if seeds == 1 { "run" } else { "runs" },
            {
                let run = run_text(sim0, &r.experiment.profile, false)
                    .split("; ")
                    .skip(1)
                    .collect::<Vec<_>>()
                    .join("; ");
                if ends.len() > 1 {
                    run.replace(&format!(" to t = {}", sim0.time.t_end), "")
                } else {
                    run
                }
            }
        ),
        "states from the classifier (docs/classifier.md); letters: each state's mark; boxed: the paper's named points"
            .into(),
    ];
    if ends.len() > 1 {
        let t: Vec<String> = ends.iter().map(|t| format!("{t}")).collect();
        notes.push(format!(
            "each run to its own end time ({}): the named points are the panels' runs",
            t.join(", ")
        ));
    }
    notes.extend(comparisons);
    Ok(StateDiagram {
        title: title.to_string(),
        x_label: "λ / E (strain–nematic coupling)".into(),
        y_label: "ζ / E (effective activity)".into(),
        categories: cats,
        notes,
        width: fig.width.unwrap_or(1500),
        height: fig.height.unwrap_or(1100),
        cells,
    })
}

/// Names the cell of the paper's point `m` (at `λ = l`) and says what the
/// runs there are, against the paper's state where it names one.
fn name_and_compare(cells: &mut [StateCell], m: &spec::manifest::MarkerSpec, l: f64) -> String {
    let names: Vec<&str> = analysis::states::CATEGORIES.iter().map(|c| c.name).collect();
    let Some(cell) = cells
        .iter_mut()
        .find(|c| (c.x - l).abs() < 1e-12 && (c.y - m.zeta).abs() < 1e-12)
    else {
        return format!("{}: no run at λ = {l}, ζ = {}", m.label, m.zeta);
    };
    cell.name = Some(m.label.clone());
    let total: usize = cell.counts.iter().sum();
    let found: Vec<String> = cell
        .counts
        .iter()
        .enumerate()
        .filter(|(_, n)| **n > 0)
        .map(|(k, n)| format!("{n}/{total} {}", names[k]))
        .collect();
    let verdict = match &m.paper {
        Some(paper) => {
            // The paper's state name covers one or more categories (any
            // direction of a travelling wave is its "travelling wave").
            let agree: usize = match State::ALL.iter().find(|s| s.name() == paper) {
                Some(&state) => analysis::states::CATEGORIES
                    .iter()
                    .zip(&cell.counts)
                    .filter(|(c, _)| c.category.is_state(state))
                    .map(|(_, n)| n)
                    .sum(),
                None => 0,
            };
            format!(
                "paper: {paper}; {} — {}",
                found.join(", "),
                match agree {
                    0 => "differs".to_string(),
                    n if n == total => "agrees".to_string(),
                    n => format!("agrees in {n} of {total}"),
                }
            )
        }
        None => found.join(", "),
    };
    format!("{} (λ = {}, ζ = {}): {verdict}", m.label, signed(l), signed(m.zeta))
}

/// Fig. 1d/1e markers from an experiment of nonlinear runs, with the onset
/// of the runs' own linear theory (their `q₀` and `h′`) and the fraction of
/// markers on its predicted side.
pub struct Markers {
    pub markers: Vec<SimulationMarker>,
    pub boundary: Vec<Option<f64>>,
    pub boundary_label: String,
    pub notes: Vec<String>,
}

pub fn markers(store: &Store, d: &Resolved, activity: Activity, psi_cells: &[f64]) -> Result<Markers> {
    let mut markers = vec![];
    let (mut agree, mut total) = (0, 0);
    let mut shell = None;
    let mut disagreements = vec![];
    for p in &d.points {
        let h = &p.hash;
        let RunSpec::Simulation { sim, .. } = &p.spec else {
            bail!("{}: simulation markers come from simulations", d.experiment.id)
        };
        // The other activity's runs are not drawn here (and not opened).
        if sim.model.zeta_over_e() * activity.sign() <= 0.0 {
            continue;
        }
        let res = store.open_result(h)?;
        let a = analyse(&res)?;
        // Parameters from the result file itself (its hashed resolved spec).
        let model = a.model;
        let zeta = model.zeta_over_e();
        let unstable = a.is_unstable();
        let sh = Shell::cylinder(model.h_prime(), sim.initial.q0);
        shell = Some(sh);
        let psi = sim.initial.director_deg.to_radians();
        let domain = Domain {
            lz_over_r: sim.grid.lz / sim.grid.radius,
        };
        let sigma_prime = domain.max_growth(&sh, zeta, psi).0;
        let predicted = sigma_prime > 0.0;
        // Eq. (11)'s σ′ in model time units.
        let sigma = sigma_prime * model.rate_unit();
        total += 1;
        if predicted == unstable {
            agree += 1;
        } else {
            disagreements.push(format!(
                "ζ = {zeta}, ψ = {}°: σ = {sigma:.1e}, σT = {:.2}",
                sim.initial.director_deg,
                sigma * sim.time.t_end
            ));
        }
        markers.push(SimulationMarker {
            zeta_abs: zeta.abs(),
            psi,
            unstable,
        });
    }
    let Some(sh) = shell else {
        bail!("{}: no run has activity of this map's sign", d.experiment.id)
    };
    let boundary = psi_cells
        .iter()
        .map(|&psi| {
            linear::stability_map::closed_form_applies(psi, activity)
                .then(|| activity.sign() * sh.onset_closed_form(psi))
        })
        .collect();
    let mut notes = vec![
        format!(
            "Simulation markers ({}): {agree} of {total} on the side predicted by the runs' own linear theory",
            d.experiment.id
        ),
        format!(
            "(eq. 11 on the runs' domain modes, q₀ = {:.4}, h′ = {:.3e}; orange: its continuum onset)",
            sh.q0, sh.h_prime
        ),
    ];
    for dis in &disagreements {
        notes.push(format!("  off: {dis}"));
    }
    Ok(Markers {
        markers,
        boundary,
        boundary_label: "runs' own onset ζ_{c}".into(),
        notes,
    })
}
