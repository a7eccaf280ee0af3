//! A run file → its classification and the observables the Fig. 2 panels
//! and regression data use, through the pure functions of the `analysis`
//! crate.

use analysis::classify::{classify, Classification, RunData, Thresholds};
use analysis::kymograph::{orientation_kymograph, Kymograph};
use analysis::spectrum::{pattern, structure_factor, Pattern, PatternThresholds};
use analysis::Plane;
use anyhow::{Context, Result};
use serde::Serialize;
use store::ResultReader;

#[derive(Clone, Debug, Serialize)]
pub struct RunAnalysis {
    pub classification: Classification,
    /// Structure-factor pattern of the final frame.
    pub pattern: Pattern,
    pub t_end: f64,
    pub w_rms_initial: f64,
    pub w_rms_final: f64,
    pub psi_final: f64,
    pub phi_final: f64,
}

/// The series a classifier and the Fig. 2 panels read.
pub struct Series {
    pub t: Vec<f64>,
    pub w_rms: Vec<f64>,
    pub psi_mean: Vec<f64>,
    pub phi_w: Vec<f64>,
    pub lz: f64,
    pub nz: usize,
}

pub fn series(res: &ResultReader) -> Result<Series> {
    Ok(Series {
        t: res.array_1d("series/time")?,
        w_rms: res.array_1d("series/w_rms")?,
        psi_mean: res.array_1d("series/psi_mean")?,
        phi_w: res.array_1d("series/phi_w")?,
        lz: res.attr_f64("lz")?,
        nz: res.attr_f64("nz")? as usize,
    })
}

/// A kymograph of the line `line` (one of `model::diagnostics::AXIAL_LINES`).
pub fn kymograph(res: &ResultReader, s: &Series, line: &str) -> Result<Kymograph> {
    let (shape, values) = res.array(&format!("lines/{line}"))?;
    anyhow::ensure!(shape == [s.t.len(), s.nz], "lines/{line}: shape {shape:?}");
    Ok(Kymograph {
        t: s.t.clone(),
        lz: s.lz,
        nz: s.nz,
        values,
    })
}

/// The director-angle kymograph from the `q1_<at>`, `q2_<at>` lines.
pub fn orientation_lines(res: &ResultReader, s: &Series, at: &str) -> Result<Kymograph> {
    let (_, q1) = res.array(&format!("lines/q1_{at}"))?;
    let (_, q2) = res.array(&format!("lines/q2_{at}"))?;
    Ok(orientation_kymograph(&s.t, s.lz, s.nz, &q1, &q2))
}

/// The final frame's plane and `w`.
pub fn final_w(res: &ResultReader) -> Result<(Plane, Vec<f64>)> {
    let frames = res.array_1d("time")?.len();
    let plane = Plane {
        nz: res.attr_f64("nz")? as usize,
        ns: res.attr_f64("ns")? as usize,
        lz: res.attr_f64("lz")?,
        ls: 2.0 * std::f64::consts::PI * res.attr_f64("model_R")?,
    };
    Ok((plane, res.frame("fields/w", frames - 1)?))
}

pub fn analyse(res: &ResultReader) -> Result<RunAnalysis> {
    let ctx = || format!("analysing {}", res.path().display());
    let s = series(res).with_context(ctx)?;
    let (plane, w) = final_w(res).with_context(ctx)?;
    let pat = pattern(&structure_factor(plane, &w), &PatternThresholds::default());
    let w_lines = kymograph(res, &s, "w_s0").with_context(ctx)?;
    let psi_lines = orientation_lines(res, &s, "s0").with_context(ctx)?;
    let c = classify(
        &RunData {
            t: &s.t,
            w_rms: &s.w_rms,
            psi_mean: &s.psi_mean,
            phi_w: &s.phi_w,
            w_lines: &w_lines,
            psi_lines: &psi_lines,
            pattern: &pat,
        },
        &Thresholds::default(),
    );
    let last = s.t.len() - 1;
    Ok(RunAnalysis {
        classification: c,
        pattern: pat,
        t_end: s.t[last],
        w_rms_initial: s.w_rms[0],
        w_rms_final: s.w_rms[last],
        psi_final: s.psi_mean[last],
        phi_final: s.phi_w[last],
    })
}

/// `state (reason); pattern λ, φ; ⟨ψ⟩, ⟨φ⟩ at t_end`.
pub fn one_line(a: &RunAnalysis) -> String {
    let c = &a.classification;
    let pk = match (a.pattern.primary, a.pattern.partner) {
        (Some(p), Some(q)) => format!(
            "peaks λ = {:.1} at φ = {:+.1}° and λ = {:.1} at φ = {:+.1}°",
            p.wavelength,
            p.phi.to_degrees(),
            q.wavelength,
            q.phi.to_degrees()
        ),
        (Some(p), None) => format!(
            "peak λ = {:.1} at φ = {:+.1}° ({:.0} % of variance)",
            p.wavelength,
            p.phi.to_degrees(),
            100.0 * p.weight
        ),
        _ => "flat".into(),
    };
    format!(
        "{} ({}); {pk}; t = {}: rms w = {:.3e}, ⟨ψ⟩ = {:+.1}°, ⟨φ⟩ = {:+.1}°",
        c.state.name(),
        c.reason,
        a.t_end,
        a.w_rms_final,
        a.psi_final.to_degrees(),
        a.phi_final.to_degrees()
    )
}
