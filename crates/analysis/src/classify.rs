//! The state classifier, version 2 (issue 10): stable, stationary stripes,
//! stationary diamonds, oscillating, travelling wave, rotating, domain
//! mosaic, or other — each with the numbers that decided it.
//!
//! Decision order, each step with the thresholds of [`Thresholds`]
//! (documented with their reasons in docs/classifier.md):
//! 1. **stable** if the perturbation dies away: rms `w` ends no higher than
//!    it started and still falls by more than `still_decaying` over the
//!    analysed window (the last `analysed_fraction` of the run).
//! 2. **travelling wave** if a director kymograph `e^{2iψ}` along `z` or
//!    along `s` has a `±m` pair that travels (one-sided, or both components
//!    moving the same way: [`crate::kymograph`]), moved at least
//!    `travel_wavelengths`, along a phase line with rms residual at most
//!    `max_phase_residual` radians per wavelength travelled, and carries at
//!    least `min_wave_coherence` of the line's non-uniform power and
//!    `min_wave_strength` of all its power (a weak modulation riding on a
//!    director that turns as a whole is not a wave).
//! 3. **oscillating** if `ψ̄(t)` or `φ̄(t)` (unwrapped) swings about a fixed
//!    mean ([`crate::temporal::oscillation_about_mean`]) with amplitude at
//!    least `min_oscillation_amplitude`, over the window from saturation
//!    (rms `w` first at half its analysed-window median) to the end, so
//!    that periods up to two thirds of that window are measured.
//! 4. **rotating** if `ψ̄` turns steadily by at least `min_rotation` over the
//!    analysed window ([`crate::temporal::rotation`]): rate, half-turn
//!    period, and the lag of `φ̄` when it follows at the same mean rate
//!    (within `follow_tolerance`).
//! 5. **domain mosaic** if the director uniformity `A = |⟨Q⟩|/⟨|Q|⟩`
//!    averages below `max_mosaic_uniformity` over the analysed window; the
//!    ±½ disclinations of the final frame are counted.
//! 6. **stationary** if `ψ̄` and `φ̄` each stay within `steady_angle` and the
//!    pattern `w − ⟨w⟩` changes by at most `max_change_rate` (relative, per
//!    unit time) between the last two frames: **diamonds** when the final
//!    band-limited structure factor has a mirror pair and local windows
//!    hold both modes ([`crate::local`]: two-mode fraction at least
//!    `min_two_mode_fraction`), **stripes** otherwise.
//! 7. otherwise **other** (drifting, evolving or irregular), with the reason.

use crate::director_waves::{plane_wave, ModeSeries, PlaneWave};
use crate::growth::{fit_growth, GrowthFit, GrowthSettings};
use crate::kymograph::{wave, ComplexKymograph, Wave};
use crate::local::LocalModes;
use crate::orientation::{unwrap_nematic, Defects, Winding};
use crate::spectrum::{Pattern, PatternKind};
use crate::temporal::{
    behaviour, cross_lag, oscillation_about_mean, phase_lag, rotation, trend, Behaviour, Oscillation,
};
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum State {
    Stable,
    StationaryStripes,
    StationaryDiamonds,
    Oscillating,
    TravellingWave,
    Rotating,
    DomainMosaic,
    Other,
    Winding,
}

impl State {
    /// Codes 0–4 are those of classifier version 1, 5–7 of version 2.
    pub const ALL: [State; 9] = [
        State::Stable,
        State::StationaryStripes,
        State::StationaryDiamonds,
        State::Oscillating,
        State::TravellingWave,
        State::Rotating,
        State::DomainMosaic,
        State::Other,
        State::Winding,
    ];

    pub fn name(self) -> &'static str {
        match self {
            State::Stable => "stable",
            State::StationaryStripes => "stationary stripes",
            State::StationaryDiamonds => "stationary diamonds",
            State::Oscillating => "oscillating",
            State::TravellingWave => "travelling wave",
            State::Rotating => "rotating",
            State::DomainMosaic => "domain mosaic",
            State::Other => "not settled",
            State::Winding => "director winding",
        }
    }

    /// A stable small integer for regression data and state-diagram colours.
    pub fn code(self) -> usize {
        State::ALL.iter().position(|s| *s == self).expect("listed")
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Thresholds {
    pub analysed_fraction: f64,
    pub still_decaying: f64,
    pub travel_wavelengths: f64,
    pub max_phase_residual: f64,
    pub min_wave_coherence: f64,
    pub min_wave_strength: f64,
    pub min_plane_wave_coherence: f64,
    pub min_oscillation_amplitude: f64,
    pub min_half_cycles: usize,
    pub max_half_period_cv: f64,
    pub max_oscillation_trend: f64,
    pub min_rotation: f64,
    pub max_rotation_residual: f64,
    pub follow_tolerance: f64,
    pub min_lag_correlation: f64,
    pub max_mosaic_uniformity: f64,
    pub steady_angle: f64,
    pub max_change_rate: f64,
    pub min_two_mode_fraction: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            analysed_fraction: 0.5,
            still_decaying: 0.05,
            travel_wavelengths: 1.0,
            max_phase_residual: 0.5,
            min_wave_coherence: 0.3,
            min_wave_strength: 0.1,
            min_plane_wave_coherence: 0.3,
            min_oscillation_amplitude: 5f64.to_radians(),
            // Four half-periods (five crossings of the mean): two whole
            // periods inside the run before it is called an oscillation; a
            // swing seen for less is "not settled by T", since a longer run
            // may show it is something else.
            min_half_cycles: 4,
            max_half_period_cv: 0.35,
            max_oscillation_trend: 0.5,
            min_rotation: 90f64.to_radians(),
            max_rotation_residual: 0.25,
            follow_tolerance: 0.5,
            min_lag_correlation: 0.5,
            max_mosaic_uniformity: 0.7,
            steady_angle: 3f64.to_radians(),
            max_change_rate: 3e-5,
            min_two_mode_fraction: 0.5,
        }
    }
}

/// Which line a kymograph runs along, and of what.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LineKind {
    DirectorAlongZ,
    DirectorAlongS,
    WAlongZ,
    WAlongS,
}

impl LineKind {
    pub fn name(self) -> &'static str {
        match self {
            LineKind::DirectorAlongZ => "exp(2iψ) along z",
            LineKind::DirectorAlongS => "exp(2iψ) along s",
            LineKind::WAlongZ => "w along z",
            LineKind::WAlongS => "w along s",
        }
    }

    pub(crate) fn is_director(self) -> bool {
        matches!(self, LineKind::DirectorAlongZ | LineKind::DirectorAlongS)
    }
}

/// The wave of one kymograph over the analysed window.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct LineWave {
    pub line: LineKind,
    pub wave: Wave,
}

/// What the classifier reads of a run.
pub struct RunData<'a> {
    pub t: &'a [f64],
    pub w_rms: &'a [f64],
    /// `ψ̄(t)` and the structure-tensor `φ̄(t)`, wrapped (unwrapped here).
    pub psi_mean: &'a [f64],
    pub phi_w: &'a [f64],
    /// `A(t) = |⟨Q⟩|/⟨|Q|⟩`.
    pub uniformity: &'a [f64],
    /// Kymographs (complex; `w` as real parts) of each [`LineKind`].
    pub lines: Vec<(LineKind, &'a ComplexKymograph)>,
    /// The director's long waves at every series row; `None` for results
    /// that predate them (the wave is then read from the lines alone).
    pub modes: Option<ModeSeries<'a>>,
    /// The final frame's winding of the director.
    pub winding: Winding,
    /// The final frame's band-limited structure-factor pattern.
    pub pattern: &'a Pattern,
    /// The two-mode test of the final frame (`None` without a mirror pair).
    pub local: Option<LocalModes>,
    /// ±½ disclinations of the final frame.
    pub defects: Defects,
    /// `‖Δ(w − ⟨w⟩)‖ / ‖w − ⟨w⟩‖ / Δt` between the last two frames.
    pub change_rate: Option<f64>,
}

/// What kind of "other" a run is (display only; the state stays `Other`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum OtherKind {
    /// `ψ̄` or `φ̄` drifts steadily, less than a rotation.
    Drifting,
    /// Orientations steady, the pattern still changing (growth, coarsening).
    Evolving,
    Irregular,
}

impl OtherKind {
    pub fn name(self) -> &'static str {
        match self {
            OtherKind::Drifting => "drifting orientation",
            OtherKind::Evolving => "pattern still evolving",
            OtherKind::Irregular => "irregular",
        }
    }
}

/// A rotating director: `rate` and `half_turn_period` of `ψ̄`; `phi_rate`
/// of `φ̄`; when `φ̄` follows at the same mean rate, the `lag` of its jerks
/// behind those of `ψ̄` ([`crate::temporal::cross_lag`], with its peak
/// correlation) and the mean `offset` `φ̄ − ψ̄` (modulo π).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct RotationReading {
    #[serde(rename = "rate_deg_per_time", serialize_with = "crate::units::deg")]
    pub rate: f64,
    pub half_turn_period: f64,
    #[serde(rename = "phi_rate_deg_per_time", serialize_with = "crate::units::deg")]
    pub phi_rate: f64,
    pub lag: Option<f64>,
    pub lag_correlation: Option<f64>,
    #[serde(rename = "offset_deg", serialize_with = "crate::units::deg_opt")]
    pub offset: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Classification {
    pub state: State,
    /// For `Other`: which kind.
    pub other: Option<OtherKind>,
    pub reason: String,
    pub growth: Option<GrowthFit>,
    /// Behaviour of `ψ̄`, `φ̄` over the analysed window.
    pub psi: Behaviour,
    pub phi: Behaviour,
    /// `A` at the end, and averaged over the analysed window.
    pub uniformity_final: f64,
    pub uniformity_mean: f64,
    pub defects: Defects,
    /// Every kymograph's strongest `±m` pair over the analysed window.
    pub waves: Vec<LineWave>,
    /// The travelling wave that decided the state, else the director line
    /// that moved most.
    pub wave: Option<LineWave>,
    /// The director's strongest long-wave pair over the window, read in 2-D
    /// (its direction, wavevector and speed); `None` without `/modes`.
    pub plane_wave: Option<PlaneWave>,
    pub winding: Winding,
    pub oscillation: Option<Oscillation>,
    /// Period and lag of `φ̄` behind `ψ̄` when oscillating.
    pub period: Option<f64>,
    pub lag: Option<f64>,
    pub rotation: Option<RotationReading>,
    pub local: Option<LocalModes>,
    pub change_rate: Option<f64>,
}

fn range(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    hi - lo
}

fn median(x: &[f64]) -> f64 {
    let mut v = x.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The travelling-wave test shared by the line and the 2-D readings: one-way
/// motion over at least `travel_wavelengths` along a straight phase line,
/// with enough of the power (`min_coherence` differs between the readings).
fn moves_as_a_wave(
    travelling: bool,
    travelled: f64,
    residual: f64,
    coherence: f64,
    strength: f64,
    min_coherence: f64,
    th: &Thresholds,
) -> bool {
    travelling
        && travelled >= th.travel_wavelengths
        && residual <= th.max_phase_residual * travelled.max(1.0)
        && coherence >= min_coherence
        && strength >= th.min_wave_strength
}

/// Whether a line's pair counts as a travelling wave.
fn travels(w: &Wave, th: &Thresholds) -> bool {
    let d = &w.dominant;
    moves_as_a_wave(
        w.travelling,
        d.travelled_wavelengths,
        d.phase_residual,
        w.coherence,
        w.strength,
        th.min_wave_coherence,
        th,
    )
}

/// The same test for a 2-D pair of the director's long waves.
fn travels_2d(w: &PlaneWave, th: &Thresholds) -> bool {
    let d = &w.dominant;
    moves_as_a_wave(
        w.travelling,
        d.travelled_wavelengths,
        d.phase_residual,
        w.coherence,
        w.strength,
        th.min_plane_wave_coherence,
        th,
    )
}

pub fn classify(d: &RunData, th: &Thresholds) -> Classification {
    let n = d.t.len();
    assert!(n >= 2, "a series of at least two rows expected");
    let growth = fit_growth(d.t, d.w_rms, &GrowthSettings::default());
    let (w0, w1) = (d.w_rms[0], d.w_rms[n - 1]);
    let start = (((1.0 - th.analysed_fraction) * n as f64).floor() as usize).min(n - 2);
    let t = &d.t[start..];
    let psi_all = unwrap_nematic(d.psi_mean);
    let phi_all = unwrap_nematic(d.phi_w);
    let (psi, phi) = (&psi_all[start..], &phi_all[start..]);
    let psi_b = behaviour(t, psi, th.steady_angle);
    let phi_b = behaviour(t, phi, th.steady_angle);
    let waves: Vec<LineWave> = d
        .lines
        .iter()
        .filter_map(|(line, k)| wave(&k.since(t[0])).map(|wave| LineWave { line: *line, wave }))
        .collect();
    let a_window = &d.uniformity[start..];
    let plane = d.modes.and_then(|m| plane_wave(&m.since(t[0])));
    let mut out = Classification {
        state: State::Other,
        other: None,
        reason: String::new(),
        growth,
        psi: psi_b,
        phi: phi_b,
        uniformity_final: d.uniformity[n - 1],
        uniformity_mean: a_window.iter().sum::<f64>() / a_window.len() as f64,
        defects: d.defects,
        waves: waves.clone(),
        wave: waves
            .iter()
            .filter(|w| w.line.is_director())
            .max_by(|a, b| {
                a.wave
                    .dominant
                    .travelled_wavelengths
                    .total_cmp(&b.wave.dominant.travelled_wavelengths)
            })
            .copied(),
        plane_wave: plane,
        winding: d.winding,
        oscillation: None,
        period: None,
        lag: None,
        rotation: None,
        local: d.local,
        change_rate: d.change_rate,
    };

    // 1. Stable.
    let w_window = d.w_rms[start];
    if w1 <= w0 && w1 < (1.0 - th.still_decaying) * w_window {
        out.state = State::Stable;
        out.reason = format!(
            "rms w fell from {w0:.3e} to {w1:.3e}, {:.0} % over the last {:.0} %{}",
            100.0 * (1.0 - w1 / w_window),
            100.0 * th.analysed_fraction,
            growth.map_or(String::new(), |g| format!(
                "; fitted rate {:.3e} ± {:.1e}",
                g.rate, g.stderr
            ))
        );
        return out;
    }

    // 2. Travelling wave of the director: from its 2-D long waves when the
    // run has them (the direction is the wavevector's), else from the lines.
    if let Some(p) = plane.filter(|p| travels_2d(p, th)) {
        out.state = State::TravellingWave;
        out.reason = format!(
            "a director wave {}: moved {:.1} wavelengths, {:.0} % of the director's non-uniform power",
            p.describe(),
            p.dominant.travelled_wavelengths,
            100.0 * p.coherence
        );
        return out;
    }
    if let Some(lw) = waves
        .iter()
        .filter(|w| d.modes.is_none() && w.line.is_director() && travels(&w.wave, th))
        .max_by(|a, b| a.wave.coherence.total_cmp(&b.wave.coherence))
    {
        let w = lw.wave;
        out.state = State::TravellingWave;
        out.wave = Some(*lw);
        out.reason = format!(
            "{}: mode {:+} (wavelength {:.1}) moved {:.1} wavelengths at {:+.3e} per time, {:.0} % of the line's power (direction from this line only: the run has no 2-D modes)",
            lw.line.name(),
            w.dominant.mode,
            w.wavelength,
            w.dominant.travelled_wavelengths,
            w.speed(),
            100.0 * w.coherence
        );
        return out;
    }

    // 3. Oscillation about a fixed mean, from saturation on.
    let saturated_level = 0.5 * median(&d.w_rms[start..]);
    let sat = d
        .w_rms
        .iter()
        .position(|&w| w >= saturated_level)
        .unwrap_or(0)
        .min(n - 2);
    let (ts, psi_s, phi_s) = (&d.t[sat..], &psi_all[sat..], &phi_all[sat..]);
    let swing = |x: &[f64]| {
        oscillation_about_mean(
            ts,
            x,
            th.min_half_cycles,
            th.max_half_period_cv,
            th.max_oscillation_trend,
        )
        .filter(|o| o.amplitude >= th.min_oscillation_amplitude)
    };
    if let Some(o) = swing(psi_s).or_else(|| swing(phi_s)) {
        out.state = State::Oscillating;
        out.oscillation = Some(o);
        out.period = Some(o.period);
        let lag = phase_lag(ts, psi_s, phi_s, o.period);
        out.lag = Some(lag);
        out.reason = format!(
            "{} cycles of period {:.0} about {:+.1}°, amplitude {:.1}°; ⟨φ⟩ lags ⟨ψ⟩ by {lag:.0}",
            o.cycles,
            o.period,
            o.mean.to_degrees(),
            o.amplitude.to_degrees()
        );
        return out;
    }

    // 4. Steady rotation of the director.
    if let Some(r) = rotation(t, psi, th.min_rotation, th.max_rotation_residual) {
        let (phi_rate, _) = trend(t, phi);
        let follows = (phi_rate - r.rate).abs() <= th.follow_tolerance * r.rate.abs();
        let lag = follows
            .then(|| cross_lag(t, psi, phi, 0.25 * r.half_turn_period, th.min_lag_correlation))
            .flatten();
        let offset = follows.then(|| {
            let (s, c) = psi.iter().zip(phi).fold((0.0, 0.0), |(s, c), (a, b)| {
                let d = 2.0 * (b - a);
                (s + d.sin(), c + d.cos())
            });
            0.5 * f64::atan2(s, c)
        });
        out.state = State::Rotating;
        out.rotation = Some(RotationReading {
            rate: r.rate,
            half_turn_period: r.half_turn_period,
            phi_rate,
            lag: lag.map(|l| l.0),
            lag_correlation: lag.map(|l| l.1),
            offset,
        });
        out.lag = lag.map(|l| l.0);
        out.reason = format!(
            "⟨ψ⟩ turns {:+.1}° per 10⁴ (half-turn {:.0}); ⟨φ⟩ {:+.1}° per 10⁴{}; A = {:.2}",
            r.rate.to_degrees() * 1e4,
            r.half_turn_period,
            phi_rate.to_degrees() * 1e4,
            match (follows, lag) {
                (false, _) => ", not following".to_string(),
                (true, Some((l, c))) if l >= 0.0 => format!(", following {l:.0} behind (correlation {c:.2})"),
                (true, Some((l, c))) => format!(", following but {:.0} ahead (correlation {c:.2})", -l),
                (true, None) => ", following, no lag measurable".to_string(),
            },
            out.uniformity_mean
        );
        return out;
    }

    // 5. A director wound round the cylinder without defects (its mean
    // vanishes, so A is small, but it is one smooth texture), or a mosaic
    // of domains with disclinations between them.
    if out.uniformity_mean < th.max_mosaic_uniformity && d.defects.total() == 0 && d.winding.is_wound() {
        out.state = State::Winding;
        out.reason = format!(
            "the director turns {} half-turns along the axis and {} around the circumference, no disclinations (A = {:.2}){}",
            d.winding.m,
            d.winding.n,
            out.uniformity_mean,
            plane.map_or(String::new(), |p| format!(
                "; strongest long wave ({}, {}), {:.0} % of the non-uniform power, moved {:.1} wavelengths",
                p.dominant.m,
                p.dominant.n,
                100.0 * p.coherence,
                p.dominant.travelled_wavelengths
            ))
        );
        return out;
    }
    if out.uniformity_mean < th.max_mosaic_uniformity && d.defects.total() > 0 {
        out.state = State::DomainMosaic;
        out.reason = format!(
            "A = |⟨Q⟩|/⟨|Q|⟩ = {:.2} (mean over the window), {} + {} ±½ disclinations at the end",
            out.uniformity_mean, d.defects.plus_half, d.defects.minus_half
        );
        return out;
    }

    // 6. Stationary pattern.
    let angles_steady = matches!(psi_b, Behaviour::Steady { .. }) && matches!(phi_b, Behaviour::Steady { .. });
    let still = d.change_rate.is_some_and(|r| r <= th.max_change_rate);
    if angles_steady && still {
        let rate = d.change_rate.unwrap_or_default();
        match (d.pattern.kind, d.local) {
            (PatternKind::Diamonds, Some(l)) if l.two_mode_fraction >= th.min_two_mode_fraction => {
                out.state = State::StationaryDiamonds;
                out.reason = format!(
                    "steady (w changes {:.2} % per 1000); mirror pair ±φ, both in windows holding {:.0} % of it",
                    100.0 * rate * 1e3,
                    100.0 * l.two_mode_fraction
                );
            }
            (PatternKind::Flat, _) => out.reason = "steady but flat".into(),
            (kind, local) => {
                out.state = State::StationaryStripes;
                out.reason = format!(
                    "steady (w changes {:.2} % per 1000); {}",
                    100.0 * rate * 1e3,
                    match (kind, local) {
                        (PatternKind::Diamonds, Some(l)) => format!(
                            "a global mirror pair, but windows holding both carry only {:.0} % of it",
                            100.0 * l.two_mode_fraction
                        ),
                        _ => "one peak pair in the band-limited structure factor".into(),
                    }
                );
            }
        }
        if out.state != State::Other {
            return out;
        }
    }
    let drifting = |b: &Behaviour| matches!(b, Behaviour::Drifting { .. });
    out.other = Some(if drifting(&psi_b) || drifting(&phi_b) {
        OtherKind::Drifting
    } else if angles_steady {
        OtherKind::Evolving
    } else {
        OtherKind::Irregular
    });
    out.reason = format!(
        "{}: ⟨ψ⟩ changes by {:.1}°, ⟨φ⟩ by {:.1}°, w by {} per 1000{}",
        out.other.map_or("not steady", |k| k.name()),
        range(psi).to_degrees(),
        range(phi).to_degrees(),
        d.change_rate
            .map_or("an unknown amount".into(), |r| format!("{:.2} %", 100.0 * r * 1e3)),
        smooth_texture(&out, plane, th)
    );
    out
}

/// For an unsettled run of low uniformity without disclinations, what its
/// texture is: not a mosaic (no domains), not a winding (no net turn along
/// any line), but a smooth modulation of the director, named by its
/// strongest long wave.
fn smooth_texture(out: &Classification, plane: Option<PlaneWave>, th: &Thresholds) -> String {
    if out.uniformity_mean >= th.max_mosaic_uniformity || out.defects.total() > 0 {
        return String::new();
    }
    match plane {
        Some(p) => format!(
            "; A = {:.2} without disclinations or a net winding: a smooth director modulation, strongest long wave ({}, ±{}) {}, {:.0} % of all the director's power",
            out.uniformity_mean,
            p.dominant.m.abs(),
            p.dominant.n.abs(),
            p.motion(),
            100.0 * p.strength
        ),
        None => format!(
            "; A = {:.2} without disclinations or a net winding: a smooth director modulation",
            out.uniformity_mean
        ),
    }
}
