//! The nonlinear panels' drawings (issue 5): Fig. 1a–c mode renders,
//! Fig. 1d/1e simulation markers, Fig. 2a surface, 2b orientation series,
//! 2c state diagram, 2d kymograph — each built from stored results and the
//! classifier's reading of them, so a figure never claims a state the
//! classifier did not find.

use crate::analyse::{analyse, orientation_lines, series};
use crate::pipeline::Resolved;
use crate::render::sci;
use analysis::classify::{OtherKind, State};
use analysis::orientation::unwrap_nematic;
use anyhow::{bail, Result};
use figures::colormap::cyclic_half_turn;
use figures::cylinder::CylinderRender;
use figures::heatmap::Heatmap;
use figures::polar_map::SimulationMarker;
use figures::series::{Curve, TimeSeries};
use figures::state_diagram::{StateDiagram, StatePoint};
use linear::domain::Domain;
use linear::{Activity, Shell};
use spec::{FigureSection, RunSpec};
use std::f64::consts::PI;
use store::Store;

const DEFAULT_EXAGGERATION: f64 = 0.12;

fn one_simulation(r: &Resolved) -> Result<(&solver::SimSpec, &str)> {
    match (&r.experiment.points[..], r.hashes.first()) {
        ([p], Some(h)) => match &p.spec {
            RunSpec::Simulation { sim, .. } => Ok((sim, h)),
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
pub fn mode_render(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<CylinderRender> {
    let (
        RunSpec::LinearMode {
            shell,
            zeta,
            psi_deg,
            alpha_prime,
            n,
        },
        Some(hash),
    ) = (&r.experiment.points[0].spec, r.hashes.first())
    else {
        bail!("{}: a mode render draws one linear mode", r.experiment.id)
    };
    let res = store.open_result(hash)?;
    let eps = fig.exaggeration.unwrap_or(DEFAULT_EXAGGERATION);
    let length = 2.0 * PI;
    let (nz, ns) = (96, 144);
    let mut w = vec![0.0; nz * ns];
    for i in 0..nz {
        for j in 0..ns {
            let z = length * (i as f64 + 0.5) / nz as f64;
            let theta = 2.0 * PI * (j as f64 + 0.5) / ns as f64;
            w[i * ns + j] = (alpha_prime * z + *n as f64 * theta).cos();
        }
    }
    let sigma = res.attr_f64("sigma")?;
    let zc = res.attr_f64("zeta_c_of_mode")?;
    Ok(CylinderRender {
        title: title.to_string(),
        notes: vec![
            format!(
                "mode α′ = αR = {alpha_prime}, n = {n} (wavevector angle φ = {:.0}°); director ψ = {psi_deg}° (glyphs)",
                res.attr_f64("phi")?.to_degrees()
            ),
            format!(
                "eq. (11) at ζ = {zeta}: σ = {sigma:.4} ({}); this mode's onset ζc = {zc:.4}; h′ = {}, q₀ = {}",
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
        glyph_every: (8, 8),
        glyph_length: 0.22,
    })
}

/// Fig. 2a: the final frame on the cylinder, `w − ⟨w⟩` exaggerated.
pub fn surface_render(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<CylinderRender> {
    let (sim, hash) = one_simulation(r)?;
    let res = store.open_result(hash)?;
    let a = analyse(&res)?;
    let g = sim.grid;
    let k = res.array_1d("time")?.len() - 1;
    let (w, q1, q2) = (
        res.frame("fields/w", k)?,
        res.frame("fields/q1", k)?,
        res.frame("fields/q2", k)?,
    );
    let (si, sj) = (stride(g.nz, 160), stride(g.ns, 220));
    let (nz, ns) = (g.nz / si, g.ns / sj);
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
    Ok(CylinderRender {
        title: title.to_string(),
        notes: vec![
            format!("t = {}; classified: {} ({})", a.t_end, c.state.name(), c.reason),
            format!(
                "ζ = {}, λ = {}, p = {}; grid {} × {}, Lz = {}, R = {}; profile {}",
                sim.model.zeta,
                sim.model.lambda,
                pressure_text(sim),
                g.nz,
                g.ns,
                g.lz,
                g.radius,
                r.experiment.profile
            ),
            format!(
                "w − ⟨w⟩ (⟨w⟩ = {mean:.3}) exaggerated: max |w − ⟨w⟩| = {amp:.3} drawn as {eps} R; glyphs: director"
            ),
        ],
        width: fig.width.unwrap_or(1600),
        height: fig.height.unwrap_or(950),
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

pub fn pressure_text(sim: &solver::SimSpec) -> String {
    match sim.model.pressure {
        model::Pressure::Balanced => "balanced".into(),
        model::Pressure::Value(p) => format!("{p}"),
    }
}

/// Fig. 2b: `⟨ψ⟩(t)` and `⟨φ⟩(t)`, unwrapped, in degrees.
pub fn orientation_series(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<TimeSeries> {
    let (sim, hash) = one_simulation(r)?;
    let res = store.open_result(hash)?;
    let s = series(&res)?;
    let a = analyse(&res)?;
    let c = &a.classification;
    let psi = unwrap_nematic(&s.psi_mean);
    let phi = unwrap_nematic(&s.phi_w);
    let deg = |t: &[f64], v: &[f64]| t.iter().zip(v).map(|(a, b)| (*a, b.to_degrees())).collect();
    let measured = match (c.state, c.period, c.lag) {
        (State::Oscillating, Some(p), Some(l)) => format!(
            "oscillating: period {p:.0}, ⟨φ⟩ lags ⟨ψ⟩ by {l:.0} ({:.0}°)",
            360.0 * l / p
        ),
        _ => format!("no oscillation found: classified {} ({})", c.state.name(), c.reason),
    };
    Ok(TimeSeries {
        title: title.to_string(),
        x_label: "t (model units)".into(),
        y_label: "angle (degrees, unwrapped)".into(),
        notes: vec![
            measured,
            format!(
                "ζ = {}, λ = {}; grid {} × {}, Lz = {}; {}; profile {}",
                sim.model.zeta,
                sim.model.lambda,
                sim.grid.nz,
                sim.grid.ns,
                sim.grid.lz,
                sim.time.scheme,
                r.experiment.profile
            ),
            "⟨φ⟩: principal axis of the structure tensor ⟨∇w ∇wᵀ⟩ (wavevector angle of stripes)".into(),
        ],
        width: fig.width.unwrap_or(1400),
        height: fig.height.unwrap_or(900),
        curves: vec![
            Curve {
                label: "⟨ψ⟩ nematic: ½ atan2(⟨q2⟩, ⟨q1⟩)".into(),
                points: deg(&s.t, &psi),
            },
            Curve {
                label: "⟨φ⟩ deformation".into(),
                points: deg(&s.t, &phi),
            },
        ],
    })
}

/// Fig. 2d: the director angle on the line `s = 0` against `z/R` and `tAΓ`.
pub fn kymograph(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<Heatmap> {
    let (sim, hash) = one_simulation(r)?;
    let res = store.open_result(hash)?;
    let s = series(&res)?;
    let a = analyse(&res)?;
    let k = orientation_lines(&res, &s, "s0")?;
    let (nt, nz) = (k.nt(), k.nz);
    let (st, sz) = (stride(nt, 300), stride(nz, 400));
    let (rows, cols) = (nt / st, nz / sz);
    let mut values = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            values.push(k.values[i * st * nz + j * sz].to_degrees());
        }
    }
    let at = sim.model.A * sim.model.Gamma;
    let dz = sim.grid.lz / nz as f64;
    let x_edges = (0..=cols).map(|j| (j * sz) as f64 * dz / sim.grid.radius).collect();
    let dt = if nt > 1 { s.t[1] - s.t[0] } else { 1.0 };
    let y_edges = (0..=rows)
        .map(|i| (s.t[0] + (i * st) as f64 * dt - 0.5 * dt) * at)
        .collect();
    let c = &a.classification;
    let wave = match c.wave {
        Some(w) => format!(
            "strongest axial mode {} (wavelength {:.1}): phase speed {:.2e}, moved {:.2} wavelengths (last half)",
            w.mode, w.wavelength, w.speed, w.travelled_wavelengths
        ),
        None => "no axial mode".into(),
    };
    Ok(Heatmap {
        title: title.to_string(),
        x_label: "z / R".into(),
        y_label: "t A Γ".into(),
        colour_label: "ψ (degrees, cyclic)".into(),
        notes: vec![
            format!("classified: {} ({})", c.state.name(), c.reason),
            wave,
            format!(
                "ζ = {}, λ = {}; line s = 0; grid {} × {}, Lz = {}; profile {}",
                sim.model.zeta, sim.model.lambda, sim.grid.nz, sim.grid.ns, sim.grid.lz, r.experiment.profile
            ),
        ],
        width: fig.width.unwrap_or(1300),
        height: fig.height.unwrap_or(1000),
        x_edges,
        y_edges,
        values,
        range: (-90.0, 90.0),
        ticks: vec![-90.0, -45.0, 0.0, 45.0, 90.0],
        map: |d| cyclic_half_turn(d.to_radians()),
    })
}

/// The state diagram's categories: the five named states, then "other"
/// split by kind (drifting, evolving, irregular).
fn category_names() -> Vec<String> {
    let mut v: Vec<String> = State::ALL[..5].iter().map(|s| s.name().to_string()).collect();
    for k in [OtherKind::Drifting, OtherKind::Evolving, OtherKind::Irregular] {
        v.push(format!("other: {}", k.name()));
    }
    v
}

fn display_category(c: &analysis::classify::Classification) -> usize {
    match (c.state, c.other) {
        (State::Other, Some(OtherKind::Drifting)) => 5,
        (State::Other, Some(OtherKind::Evolving)) => 6,
        (State::Other, _) => 7,
        (s, _) => s.code(),
    }
}

/// Fig. 2c: every run of the sweep at `(λ, ζ)`, coloured by its state.
pub fn state_diagram(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<StateDiagram> {
    let mut points = vec![];
    let mut counts = [0usize; 8];
    for (p, h) in r.experiment.points.iter().zip(&r.hashes) {
        let RunSpec::Simulation { sim, .. } = &p.spec else {
            bail!("{}: a state diagram draws simulations", r.experiment.id)
        };
        let a = analyse(&store.open_result(h)?)?;
        let state = display_category(&a.classification);
        counts[state] += 1;
        let (x, y) = (sim.model.lambda, sim.model.zeta);
        let name = fig
            .markers
            .iter()
            .find(|m| m.lambda.is_some_and(|l| (l - x).abs() < 1e-12) && (m.zeta - y).abs() < 1e-12)
            .map(|m| m.label.clone());
        points.push(StatePoint { x, y, state, name });
    }
    let sim0 = match &r.experiment.points[0].spec {
        RunSpec::Simulation { sim, .. } => sim,
        _ => unreachable!("checked above"),
    };
    let names = category_names();
    let summary: Vec<String> = names
        .iter()
        .zip(counts)
        .filter(|(_, n)| *n > 0)
        .map(|(s, n)| format!("{n} {s}"))
        .collect();
    Ok(StateDiagram {
        title: title.to_string(),
        x_label: "λ / E (strain–nematic coupling)".into(),
        y_label: "ζ / E (effective activity)".into(),
        state_names: names,
        notes: vec![
            format!("{} runs: {}", points.len(), summary.join(", ")),
            format!(
                "grid {} × {}, Lz = {}, t_end = {}, director {}°; {}; profile {}",
                sim0.grid.nz,
                sim0.grid.ns,
                sim0.grid.lz,
                sim0.time.t_end,
                sim0.initial.director_deg,
                sim0.time.scheme,
                r.experiment.profile
            ),
            "states from the classifier (README, \"State classifier\"); ringed: the paper's named points".into(),
        ],
        width: fig.width.unwrap_or(1400),
        height: fig.height.unwrap_or(1000),
        points,
    })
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

/// A run counts as unstable when its fitted growth rate of rms `w` is
/// positive (or, with no linear window, when rms `w` grew).
pub fn run_is_unstable(a: &crate::analyse::RunAnalysis) -> bool {
    match a.classification.growth {
        Some(g) => g.rate > 0.0,
        None => a.w_rms_final > a.w_rms_initial,
    }
}

pub fn markers(store: &Store, d: &Resolved, activity: Activity, psi_cells: &[f64]) -> Result<Markers> {
    let mut markers = vec![];
    let (mut agree, mut total) = (0, 0);
    let mut shell = None;
    let mut disagreements = vec![];
    for (p, h) in d.experiment.points.iter().zip(&d.hashes) {
        let RunSpec::Simulation { sim, .. } = &p.spec else {
            bail!("{}: simulation markers come from simulations", d.experiment.id)
        };
        let zeta = sim.model.zeta / sim.model.E;
        if zeta * activity.sign() <= 0.0 {
            continue;
        }
        let res = store.open_result(h)?;
        let a = analyse(&res)?;
        let unstable = run_is_unstable(&a);
        let sh = Shell::cylinder(sim.model.h_prime(), sim.initial.q0);
        shell = Some(sh);
        let psi = sim.initial.director_deg.to_radians();
        let domain = Domain {
            lz_over_r: sim.grid.lz / sim.grid.radius,
        };
        let sigma_prime = domain.max_growth(&sh, zeta, psi).0;
        let predicted = sigma_prime > 0.0;
        // Eq. (11)'s σ′ in model time units: σ = σ′ h E / (γ R²).
        let sigma = sigma_prime * sim.model.h * sim.model.E / (sim.model.gamma * sim.model.R * sim.model.R);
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
        boundary_label: "runs' own onset ζc".into(),
        notes,
    })
}
