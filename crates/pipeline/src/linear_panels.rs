//! The linear panels' drawings (Fig. 1d–f): polar stability maps with
//! their simulation markers, and growth spectra, built from stored results.

use crate::resolved::Resolved;
use anyhow::{bail, Result};
use figures::polar_map::{LabelledPoint, PolarMap};
use figures::spectra::{Spectra, SpectrumCurve};
use figures::style::{parse_hex, sci, STABLE, UNSTABLE};
use spec::FigureSection;
use spec::RunSpec;
use store::Store;

fn q0_text(q0: f64) -> String {
    if (q0 - 0.5).abs() < 1e-15 {
        "½".into()
    } else if (q0 - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-15 {
        "1/√2".into()
    } else {
        format!("{q0}")
    }
}

fn short_hashes(r: &Resolved) -> Vec<&str> {
    r.points.iter().map(|p| &p.hash[..10]).collect()
}

/// Fig. 1d/1e: the `stability-map` result of `r`, with the simulations of
/// `deps` (if any) as markers.
pub fn stability_map(
    store: &Store,
    r: &Resolved,
    deps: &[Resolved],
    fig: &FigureSection,
    title: &str,
) -> Result<PolarMap> {
    let title = title.to_string();
    let short = short_hashes(r);
    let Some((RunSpec::LinearStabilityMap { .. }, hash)) = r.points.first().map(|p| (&p.spec, &p.hash)) else {
        bail!(
            "{}: a polar-stability-map figure needs one stability-map result",
            r.experiment.id
        )
    };
    let res = store.open_result(hash)?;
    // Every parameter from the result itself.
    let stored = results::linear::StabilityMap::read(&res)?;
    let (sigma, zc, cf, applies) = (
        &stored.sigma_max,
        &stored.onset.zeta_c,
        &stored.onset.closed_form,
        &stored.closed_form_applies,
    );
    let activity = match stored.attrs.activity.as_str() {
        "extensile" => linear::Activity::Extensile,
        _ => linear::Activity::Contractile,
    };
    let sign = activity.sign();
    let q0 = q0_text(stored.attrs.shell.q0);
    let markers = deps
        .first()
        .map(|d| crate::panels::markers(store, d, activity, &stored.psi))
        .transpose()?;
    let footer = markers.as_ref().map(|m| m.notes.clone()).unwrap_or_default();
    let mut notes = map_notes(&stored, sign);
    notes.push(format!("profile: {}", r.experiment.profile));
    notes.push(format!("result: {}…", short[0]));
    let map = PolarMap {
        title,
        notes,
        footer,
        width: fig.width.unwrap_or(1500),
        height: fig.height.unwrap_or(if deps.is_empty() { 1100 } else { 1400 }),
        psi: stored.psi.clone(),
        zeta_abs: stored.zeta_abs.clone(),
        unstable: sigma.iter().map(|&s| s > 0.0).collect(),
        onset_numeric: zc.iter().map(|z| (sign * z).max(0.0)).collect(),
        onset_closed_form: cf.iter().zip(applies).map(|(&c, &a)| a.then_some(sign * c)).collect(),
        closed_form_label: if stored.attrs.shell.q0 == 0.5 {
            "eq. (15): ζ_{c} = 4√h′ cos 2ψ".into()
        } else {
            format!("eq. (15): ζ_{{c}} = 2√h′ cos 2ψ / q₀, q₀ = {q0}")
        },
        points: fig
            .markers
            .iter()
            .map(|m| LabelledPoint {
                label: m.label.clone(),
                zeta_abs: m.zeta.abs(),
                psi: m.psi_deg.unwrap_or_default().to_radians(),
            })
            .collect(),
        simulations: markers.as_ref().map(|m| m.markers.clone()).unwrap_or_default(),
        runs_boundary: markers.as_ref().map(|m| (m.boundary.clone(), m.boundary_label.clone())),
        stable_color: fig.stable_color.as_deref().and_then(parse_hex).unwrap_or(STABLE),
        unstable_color: fig.unstable_color.as_deref().and_then(parse_hex).unwrap_or(UNSTABLE),
    };
    Ok(map)
}

/// The map's parameters as its side panel states them, read from the result.
fn map_notes(stored: &results::linear::StabilityMap, sign: f64) -> Vec<String> {
    vec![
        format!(
            "h′ = {}, q₀ = {}",
            sci(stored.attrs.shell.h_prime),
            q0_text(stored.attrs.shell.q0)
        ),
        format!("{} (ζ {} 0)", stored.attrs.activity, if sign > 0.0 { ">" } else { "<" }),
        match stored.attrs.lz_over_r {
            None => "modes: continuum (k, φ)".into(),
            Some(l) => format!("modes: α = 2πm/Lz, Lz/R = {l}"),
        },
        format!("grid: {} ψ × {} |ζ| cells", stored.psi.len(), stored.zeta_abs.len()),
    ]
}

/// Fig. 1f: `σ(k*, φ)` of every `spectrum` point of `r`.
pub(crate) fn growth_spectra(store: &Store, r: &Resolved, fig: &FigureSection, title: &str) -> Result<Spectra> {
    let title = title.to_string();
    let short = short_hashes(r);
    let mut curves = vec![];
    let mut params = String::new();
    for point in &r.points {
        let hash = &point.hash;
        let RunSpec::LinearSpectrum {
            shell, zeta, psi_deg, ..
        } = &point.spec
        else {
            bail!("{}: a growth-spectra figure needs spectrum results", r.experiment.id)
        };
        params = format!("h′ = {}, q₀ = {}", sci(shell.h_prime), q0_text(shell.q0));
        let sp = results::linear::Spectrum::read(&store.open_result(hash)?)?;
        let zc = shell.onset_closed_form(psi_deg.to_radians());
        curves.push(SpectrumCurve {
            label: format!(
                "{}: ζ = {zeta:+.4} ({:.2} ζ_{{c}}), ψ = {psi_deg}°",
                point.label,
                zeta / zc
            ),
            phi_deg: sp.phi.iter().map(|p| p.to_degrees()).collect(),
            sigma: sp.sigma_at_k_star,
            phi_star_deg: sp.attrs.phi_star_closed_form.to_degrees(),
            peak_phi_deg: sp.attrs.peak_phi.to_degrees(),
            peak_sigma: sp.attrs.peak_sigma,
        });
    }
    let spectra = Spectra {
        title,
        footer: format!(
            "k*² = cos²φ/√h′, {params}; profile {}\nresults {}",
            r.experiment.profile,
            short.join(" ")
        ),
        width: fig.width.unwrap_or(1400),
        height: fig.height.unwrap_or(1300),
        curves,
    };
    Ok(spectra)
}
