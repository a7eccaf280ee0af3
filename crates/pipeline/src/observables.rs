//! Summary observables of an experiment, read from its stored results: the
//! numbers regression data guards. Each carries the tolerance it is blessed
//! with by default, and the reason for it.

use crate::resolved::Resolved;
use anyhow::Result;
use results::linear::{LinearMode, Spectrum, StabilityMap};
use results::simulation::Run;
use spec::RunSpec;
use store::{ResultReader, Store};

#[derive(Clone, Debug, PartialEq)]
pub struct Observable {
    pub name: String,
    pub value: f64,
    /// Default tolerances `|a − e| ≤ atol + rtol·|e|` for new regression data.
    pub atol: f64,
    pub rtol: f64,
}

fn obs(name: String, value: f64, atol: f64, rtol: f64) -> Observable {
    Observable {
        name,
        value,
        atol,
        rtol,
    }
}

pub fn observables(r: &Resolved, store: &Store) -> Result<Vec<Observable>> {
    let mut out = vec![];
    for point in &r.points {
        let res = store.open_result(&point.hash)?;
        let label = point.label.clone();
        out.extend(match &point.spec {
            RunSpec::LinearStabilityMap { .. } => map_observables(&res)?,
            RunSpec::Simulation { .. } => simulation_observables(&label, &res)?,
            RunSpec::LinearMode { .. } => {
                let mode = LinearMode::read(&res)?;
                // Closed-form arithmetic: only libm's last bits can move it.
                vec![
                    obs(format!("{label}.sigma"), mode.sigma, 1e-12, 1e-10),
                    obs(format!("{label}.zeta_c_of_mode"), mode.zeta_c_of_mode, 1e-14, 1e-10),
                ]
            }
            RunSpec::LinearSpectrum { .. } => {
                let sp = Spectrum::read(&res)?;
                vec![
                    obs(format!("{label}.sigma_peak"), sp.attrs.peak_sigma, 1e-10, 1e-8),
                    obs(
                        format!("{label}.phi_peak_deg"),
                        sp.attrs.peak_phi.to_degrees(),
                        1e-4,
                        0.0,
                    ),
                    obs(
                        format!("{label}.phi_star_deg"),
                        sp.attrs.phi_star_closed_form.to_degrees(),
                        1e-9,
                        0.0,
                    ),
                ]
            }
        });
    }
    Ok(out)
}

/// The onset at the sample angles and the unstable share of the map.
fn map_observables(res: &ResultReader) -> Result<Vec<Observable>> {
    let mut out = vec![];
    let map = StabilityMap::read(res)?;
    let (psi, zc, phi) = (&map.samples_psi, &map.samples.zeta_c, &map.samples.phi);
    for k in 0..psi.len() {
        let tag = format!("psi={:+.4}deg", psi[k].to_degrees());
        // Brent converges to ~1e-12 relative on ζ_c; 1e-9 leaves room
        // for another libm's last-bit differences in cos.
        out.push(obs(format!("onset.zeta_c[{tag}]"), zc[k], 1e-14, 1e-9));
        // The minimum in φ is flat (ζ_c − ζ_c* ∝ δφ²), so φ* is only
        // determined to ~√ε: 1e-4 degree.
        out.push(obs(
            format!("onset.phi_star_deg[{tag}]"),
            phi[k].to_degrees(),
            1e-4,
            0.0,
        ));
    }
    let cells = map.sigma_max.len() as f64;
    let unstable = map.sigma_max.iter().filter(|&&s| s > 0.0).count() as f64;
    // A cell whose σ_max is within rounding of 0 may flip on another
    // machine: allow two cells.
    out.push(obs("map.unstable_fraction".into(), unstable / cells, 2.0 / cells, 0.0));
    Ok(out)
}

/// The state at t_end, from the series, and the analysis of the run. Runs
/// are bit-identical for any thread count; the tolerance allows another
/// libm's last bits in the initial condition, amplified by the instability.
fn simulation_observables(label: &str, res: &ResultReader) -> Result<Vec<Observable>> {
    let run = Run::open(res)?;
    let s = run.series()?;
    let last = |c: &[f64]| *c.last().expect("a series has its t = 0 row");
    let mut out = vec![
        obs(format!("{label}.final.w_rms"), last(&s.w_rms), 1e-12, 1e-6),
        obs(format!("{label}.final.w_mean"), last(&s.w_mean), 1e-12, 1e-6),
        obs(
            format!("{label}.final.psi_mean_deg"),
            last(&s.psi_mean).to_degrees(),
            1e-6,
            0.0,
        ),
        obs(format!("{label}.final.trq2_mean"), last(&s.trq2_mean), 1e-12, 1e-9),
        obs(format!("{label}.final.free_energy"), last(&s.free_energy), 1e-9, 1e-9),
    ];
    let outcome = run.outcome()?;
    let a = crate::analyse::analyse(res)?;
    // The Fig. 1d/1e marker of this run: exact.
    out.push(obs(
        format!("{label}.unstable"),
        f64::from(u8::from(a.is_unstable())),
        0.0,
        0.0,
    ));
    out.extend(analysis_observables(label, &a));
    out.push(obs(format!("{label}.steps"), outcome.steps as f64, 0.0, 0.0));
    out.push(obs(
        format!("{label}.rejected_steps"),
        outcome.rejected_steps as f64,
        0.0,
        0.0,
    ));
    Ok(out)
}

/// The classifier's outputs. Labels and mode numbers are
/// exact; derived numbers carry tolerances for another machine's last bits,
/// amplified by the instability (the growth fit's window is discrete, so a
/// borderline window could move by one sample: 1e-4 relative).
fn analysis_observables(label: &str, a: &crate::analyse::RunAnalysis) -> Vec<Observable> {
    let c = &a.classification;
    let mut out = vec![obs(
        format!("{label}.state_code[{}]", c.state.name()),
        c.state.code() as f64,
        0.0,
        0.0,
    )];
    if let Some(p) = a.pattern.primary {
        out.push(obs(format!("{label}.peak.m"), p.m as f64, 0.0, 0.0));
        out.push(obs(format!("{label}.peak.n"), p.n as f64, 0.0, 0.0));
        out.push(obs(format!("{label}.peak.wavelength"), p.wavelength, 0.0, 1e-12));
        out.push(obs(format!("{label}.peak.phi_deg"), p.phi.to_degrees(), 1e-9, 0.0));
        out.push(obs(format!("{label}.peak.weight"), p.weight, 1e-6, 0.0));
    }
    out.push(obs(
        format!("{label}.final.phi_w_deg"),
        a.phi_final.to_degrees(),
        1e-5,
        0.0,
    ));
    if let Some(g) = c.growth {
        out.push(obs(format!("{label}.growth_rate"), g.rate, 1e-12, 1e-4));
    }
    if let Some(p) = c.period {
        out.push(obs(format!("{label}.period"), p, 0.0, 1e-3));
    }
    if let Some(l) = c.lag {
        out.push(obs(format!("{label}.lag"), l, 1e-3, 1e-3));
    }
    if let Some(w) = c.wave {
        out.push(obs(format!("{label}.wave_speed"), w.wave.speed(), 1e-9, 1e-3));
    }
    // Classifier v2: uniformity, disclinations, the two-mode
    // fraction of a mirror pair, the rotation rate.
    out.push(obs(format!("{label}.final.uniformity"), c.uniformity_final, 1e-6, 0.0));
    out.push(obs(format!("{label}.defects"), c.defects.total() as f64, 0.0, 0.0));
    if let Some(l) = c.local {
        out.push(obs(
            format!("{label}.two_mode_fraction"),
            l.two_mode_fraction,
            1e-6,
            0.0,
        ));
    }
    if let Some(r) = c.rotation {
        out.push(obs(format!("{label}.rotation_rate"), r.rate, 1e-12, 1e-3));
    }
    out
}
