//! A run file → its classification and the observables the Fig. 2 panels
//! and regression data use, through the pure functions of the `analysis`
//! crate. Model parameters come from the file's own resolved spec, never
//! from a manifest.

use analysis::classify::{classify, Classification, LineKind, RunData, Thresholds};
use analysis::director_waves::ModeSeries;
use analysis::kymograph::{director_kymograph, orientation_kymograph, ComplexKymograph, Kymograph};
use analysis::local::{mirror_modes, LocalThresholds};
use analysis::orientation::{defects, winding};
use analysis::spectrum::{pattern, structure_factor, Band, Pattern, PatternThresholds};
use analysis::Plane;
use anyhow::{Context, Result};
use model::Field;
use model::ModelParams;
use results::simulation::Run;
use serde::Serialize;
use store::ResultReader;

#[derive(Clone, Debug, Serialize)]
pub struct RunAnalysis {
    pub classification: Classification,
    /// The state as the diagrams and the gallery name it (a travelling
    /// wave split by direction; "not settled by T" for `other`).
    pub category: analysis::states::Category,
    /// Band-limited structure-factor pattern of the final frame.
    pub pattern: Pattern,
    pub band: Band,
    /// Share of the final frame's variance inside the band.
    pub band_fraction: f64,
    pub t_end: f64,
    pub w_rms_initial: f64,
    pub w_rms_final: f64,
    #[serde(rename = "psi_final_deg", serialize_with = "analysis::units::deg")]
    pub psi_final: f64,
    #[serde(rename = "phi_final_deg", serialize_with = "analysis::units::deg")]
    pub phi_final: f64,
    /// The run's `[model]`, from its hashed resolved spec.
    pub model: model::ModelParams,
}

impl RunAnalysis {
    /// A run counts as unstable when its fitted growth rate of rms `w` is
    /// positive (or, with no linear window, when rms `w` grew): the Fig.
    /// 1d/1e marker, and a regression observable.
    pub(crate) fn is_unstable(&self) -> bool {
        match self.classification.growth {
            Some(g) => g.rate > 0.0,
            None => self.w_rms_final > self.w_rms_initial,
        }
    }
}

/// The series a classifier and the Fig. 2 panels read.
pub struct Series {
    pub t: Vec<f64>,
    pub w_rms: Vec<f64>,
    pub psi_mean: Vec<f64>,
    pub phi_w: Vec<f64>,
    pub uniformity: Vec<f64>,
    pub plane: Plane,
}

/// `[model]` of a run, from its `resolved_spec` attribute.
pub fn model_params(res: &ResultReader) -> Result<ModelParams> {
    Ok(results::simulation::model_params(res)?)
}

pub(crate) fn plane_of(g: model::Grid) -> Plane {
    Plane {
        nz: g.nz,
        ns: g.ns,
        lz: g.lz,
        ls: 2.0 * std::f64::consts::PI * g.radius,
    }
}

pub fn plane(res: &ResultReader) -> Result<Plane> {
    Ok(plane_of(Run::open(res)?.grid()))
}

pub fn series(res: &ResultReader) -> Result<Series> {
    let run = Run::open(res)?;
    let c = run.series()?;
    Ok(Series {
        t: c.time,
        w_rms: c.w_rms,
        psi_mean: c.psi_mean,
        phi_w: c.phi_w,
        uniformity: c.uniformity,
        plane: plane_of(run.grid()),
    })
}

/// Length and points of lines along `z` (`along_z`) or `s`.
fn line_shape(s: &Series, along_z: bool) -> (f64, usize) {
    if along_z {
        (s.plane.lz, s.plane.nz)
    } else {
        (s.plane.ls, s.plane.ns)
    }
}

fn line_values(res: &ResultReader, name: &str) -> Result<Vec<f64>> {
    Ok(Run::open(res)?.line(name)?)
}

/// A real kymograph of the line `name` (one of `model::diagnostics::LINES`).
pub fn kymograph(res: &ResultReader, s: &Series, name: &str, along_z: bool) -> Result<Kymograph> {
    let (length, n) = line_shape(s, along_z);
    Ok(Kymograph {
        t: s.t.clone(),
        length,
        n,
        values: line_values(res, name)?,
    })
}

/// The director angle along the `q1_<at>`, `q2_<at>` lines (for display).
pub(crate) fn orientation_lines(res: &ResultReader, s: &Series, at: &str, along_z: bool) -> Result<Kymograph> {
    let (length, n) = line_shape(s, along_z);
    let q1 = line_values(res, &format!("q1_{at}"))?;
    let q2 = line_values(res, &format!("q2_{at}"))?;
    Ok(orientation_kymograph(&s.t, length, n, &q1, &q2))
}

/// `e^{2iψ}` along the `q1_<at>`, `q2_<at>` lines.
pub(crate) fn director_lines(res: &ResultReader, s: &Series, at: &str, along_z: bool) -> Result<ComplexKymograph> {
    let (length, n) = line_shape(s, along_z);
    let q1 = line_values(res, &format!("q1_{at}"))?;
    let q2 = line_values(res, &format!("q2_{at}"))?;
    Ok(director_kymograph(&s.t, length, n, &q1, &q2))
}

/// Frame `k` of a field (negative: from the end).
pub fn frame(res: &ResultReader, field: Field, k: isize) -> Result<Vec<f64>> {
    Ok(Run::open(res)?.frame(field, k)?)
}

/// `‖Δ(w − ⟨w⟩)‖ / ‖w − ⟨w⟩‖ / Δt` between the last two frames.
fn change_rate(res: &ResultReader) -> Result<Option<f64>> {
    let run = Run::open(res)?;
    let times = run.times();
    if times.len() < 2 {
        return Ok(None);
    }
    let n = times.len();
    let dt = times[n - 1] - times[n - 2];
    let centred = |w: Vec<f64>| {
        let m = w.iter().sum::<f64>() / w.len() as f64;
        w.into_iter().map(move |x| x - m)
    };
    let (a, b): (Vec<f64>, Vec<f64>) = (
        centred(run.frame(Field::W, -2)?).collect(),
        centred(run.frame(Field::W, -1)?).collect(),
    );
    let diff = a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt();
    let norm = b.iter().map(|y| y * y).sum::<f64>().sqrt();
    Ok((norm > 0.0 && dt > 0.0).then(|| diff / norm / dt))
}

pub fn analyse(res: &ResultReader) -> Result<RunAnalysis> {
    let ctx = || format!("analysing {}", res.path().display());
    let s = series(res).with_context(ctx)?;
    // The classifier reads a run's course: one row is no course (a
    // failed attempt's record, or a run shorter than one series interval).
    if s.t.len() < 2 {
        anyhow::bail!(
            "{}: {} row(s) in /series; a run is classified from at least two (is it a failed attempt's record?)",
            res.path().display(),
            s.t.len()
        );
    }
    let params = model_params(res).with_context(ctx)?;
    let band = Band::around_classical(params.classical_wavelength());
    let run = Run::open(res).with_context(ctx)?;
    let (w, q1, q2) = (
        run.frame(Field::W, -1).with_context(ctx)?,
        run.frame(Field::Q1, -1).with_context(ctx)?,
        run.frame(Field::Q2, -1).with_context(ctx)?,
    );
    let sf = structure_factor(s.plane, &w);
    let limited = sf.band_limited(band);
    let band_fraction = if sf.total() > 0.0 {
        limited.total() / sf.total()
    } else {
        0.0
    };
    let pat = pattern(&limited, &PatternThresholds::default());
    let local = match (pat.primary, pat.partner) {
        (Some(a), Some(b)) => Some(mirror_modes(s.plane, &w, &a, &b, &LocalThresholds::default())),
        _ => None,
    };
    let director_z = director_lines(res, &s, "s0", true).with_context(ctx)?;
    let director_s = director_lines(res, &s, "z0", false).with_context(ctx)?;
    let w_z = kymograph(res, &s, "w_s0", true).with_context(ctx)?.to_complex();
    let w_s = kymograph(res, &s, "w_z0", false).with_context(ctx)?.to_complex();
    let modes = run.director_modes().with_context(ctx)?;
    let c = classify(
        &RunData {
            t: &s.t,
            w_rms: &s.w_rms,
            psi_mean: &s.psi_mean,
            phi_w: &s.phi_w,
            uniformity: &s.uniformity,
            lines: vec![
                (LineKind::DirectorAlongZ, &director_z),
                (LineKind::DirectorAlongS, &director_s),
                (LineKind::WAlongZ, &w_z),
                (LineKind::WAlongS, &w_s),
            ],
            modes: modes.as_ref().map(|m| ModeSeries {
                t: &m.time,
                m: &m.m,
                n: &m.n,
                coefficients: &m.coefficients,
                power: &m.power,
                lz: s.plane.lz,
                radius: params.R,
            }),
            winding: winding(s.plane.nz, s.plane.ns, &q1, &q2),
            pattern: &pat,
            local,
            defects: defects(s.plane.nz, s.plane.ns, &q1, &q2),
            change_rate: change_rate(res).with_context(ctx)?,
        },
        &Thresholds::default(),
    );
    let last = s.t.len() - 1;
    Ok(RunAnalysis {
        model: params,
        category: analysis::states::Category::of(&c),
        classification: c,
        pattern: pat,
        band,
        band_fraction,
        t_end: s.t[last],
        w_rms_initial: s.w_rms[0],
        w_rms_final: s.w_rms[last],
        psi_final: s.psi_mean[last],
        phi_final: s.phi_w[last],
    })
}

/// `state (reason); pattern λ, φ; ⟨ψ⟩, ⟨φ⟩, A at t_end`.
pub fn one_line(a: &RunAnalysis) -> String {
    let c = &a.classification;
    let pk = match (a.pattern.primary, a.pattern.partner) {
        (Some(p), Some(q)) => format!(
            "peaks λ = {:.1} at φ = {:+.1}° and λ = {:.1} at φ = {:+.1}°{}",
            p.wavelength,
            p.phi.to_degrees(),
            q.wavelength,
            q.phi.to_degrees(),
            c.local.map_or(String::new(), |l| format!(
                " (two-mode windows {:.0} %)",
                100.0 * l.two_mode_fraction
            ))
        ),
        (Some(p), None) => format!(
            "peak λ = {:.1} at φ = {:+.1}° ({:.0} % of the band's variance)",
            p.wavelength,
            p.phi.to_degrees(),
            100.0 * p.weight
        ),
        _ => "flat".into(),
    };
    let director = c.plane_wave.map_or(String::new(), |p| {
        format!(
            "; director's strongest long wave {} ({}, {:.0} % of its non-uniform power, moved {:.1} wavelengths)",
            p.describe(),
            p.motion(),
            100.0 * p.coherence,
            p.dominant.travelled_wavelengths
        )
    });
    let wound = if c.winding.is_wound() {
        format!("; director winding ({}, {})", c.winding.m, c.winding.n)
    } else {
        String::new()
    };
    format!(
        "{} ({}); {pk}{director}{wound}; t = {}: rms w = {:.3e}, ⟨ψ⟩ = {:+.1}°, ⟨φ⟩ = {:+.1}°, A = {:.2}, defects {}",
        c.state.name(),
        c.reason,
        a.t_end,
        a.w_rms_final,
        a.psi_final.to_degrees(),
        a.phi_final.to_degrees(),
        c.uniformity_final,
        c.defects.total()
    )
}

/// The pattern of one saved frame.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct FrameReading {
    pub t: f64,
    /// Band-limited pattern kind, and the two-mode fraction when it has a
    /// mirror pair.
    pub kind: analysis::spectrum::PatternKind,
    pub two_mode_fraction: Option<f64>,
    pub primary: Option<analysis::spectrum::Peak>,
}

impl FrameReading {
    /// Diamonds in the classifier's sense (global pair, both modes locally).
    pub fn diamonds(&self) -> bool {
        self.two_mode_fraction
            .is_some_and(|f| f >= Thresholds::default().min_two_mode_fraction)
    }
}

/// The pattern of every `every`-th saved frame (and the last): when rings,
/// cells and diamonds appear. A frame whose rms `w` is
/// below 1 % of the final one (the initial noise) reads as flat.
pub fn timeline(res: &ResultReader, every: usize) -> Result<Vec<FrameReading>> {
    let run = Run::open(res)?;
    let times = run.times();
    let rms = |w: &[f64]| {
        let m = w.iter().sum::<f64>() / w.len() as f64;
        (w.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / w.len() as f64).sqrt()
    };
    let final_rms = rms(&run.frame(Field::W, -1)?);
    let p = plane_of(run.grid());
    let band = Band::around_classical(model_params(res)?.classical_wavelength());
    let n = times.len();
    let mut frames: Vec<usize> = (0..n).step_by(every.max(1)).collect();
    if frames.last() != Some(&(n - 1)) {
        frames.push(n - 1);
    }
    frames
        .into_iter()
        .map(|k| {
            let w = run.frame(Field::W, k as isize)?;
            if rms(&w) < 0.01 * final_rms {
                return Ok(FrameReading {
                    t: times[k],
                    kind: analysis::spectrum::PatternKind::Flat,
                    two_mode_fraction: None,
                    primary: None,
                });
            }
            let pat = pattern(
                &structure_factor(p, &w).band_limited(band),
                &PatternThresholds::default(),
            );
            let two = match (pat.primary, pat.partner) {
                (Some(a), Some(b)) => Some(mirror_modes(p, &w, &a, &b, &LocalThresholds::default()).two_mode_fraction),
                _ => None,
            };
            Ok(FrameReading {
                t: times[k],
                kind: pat.kind,
                two_mode_fraction: two,
                primary: pat.primary,
            })
        })
        .collect()
}

/// The time from which every reading of `timeline` shows diamonds.
pub fn diamonds_since(timeline: &[FrameReading]) -> Option<f64> {
    let first_not = timeline.iter().rposition(|r| !r.diamonds());
    match first_not {
        None => timeline.first().map(|r| r.t),
        Some(k) if k + 1 < timeline.len() => Some(timeline[k + 1].t),
        Some(_) => None,
    }
}

/// `t = 40000: diamonds (two-mode 0.93), λ = 46.1 at φ = −26.1°`.
pub fn frame_line(r: &FrameReading) -> String {
    let kind = match (r.kind, r.diamonds()) {
        (_, true) => "diamonds",
        (analysis::spectrum::PatternKind::Diamonds, false) => "mirror pair, not in the same place",
        (analysis::spectrum::PatternKind::Stripes, _) => "one family",
        (analysis::spectrum::PatternKind::Flat, _) => "flat",
    };
    format!(
        "t = {}: {kind}{}{}",
        r.t,
        r.two_mode_fraction
            .map_or(String::new(), |f| format!(" (two-mode {f:.2})")),
        r.primary.map_or(String::new(), |p| format!(
            ", λ = {:.1} at φ = {:+.1}°",
            p.wavelength,
            p.phi.to_degrees()
        ))
    )
}
