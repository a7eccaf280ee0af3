//! The state classifier (issue 5, item 1): stable, stationary stripes,
//! stationary diamonds, oscillating, travelling wave, or other.
//!
//! Decision order, each step with the thresholds of [`Thresholds`]:
//! 1. **stable** if the perturbation dies away: rms `w` ends no higher than
//!    it started and is still decaying over the analysed window (the last
//!    `analysed_fraction`) by more than `still_decaying` (relative). A seeded
//!    pattern that shrinks to a finite, steady amplitude is therefore not
//!    stable. The growth fit (reported; it decides the Fig. 1d/1e markers) is
//!    not used here: from noise its window can end before the decay does.
//! 2. Only the last `analysed_fraction` of the series is used from here on.
//!    **travelling wave** if the strongest axial mode of the `w` or
//!    orientation kymograph moved at least `travel_wavelengths` wavelengths
//!    with a clean phase line (rms residual ≤ `max_phase_residual`) and
//!    carries ≥ `min_wave_coherence` of the lines' power.
//! 3. **oscillating** if the unwrapped `⟨ψ⟩(t)` or `⟨φ⟩(t)` oscillates
//!    regularly (≥ 2 cycles, period CV ≤ 0.25) with amplitude ≥
//!    `min_oscillation_amplitude`.
//! 4. **stationary** if `⟨ψ⟩` and `⟨φ⟩` stay within `steady_angle` and rms `w`
//!    within `steady_amplitude` (relative): then **diamonds** or
//!    **stripes** from the final structure factor ([`crate::spectrum::pattern`]).
//! 5. otherwise **other** (drifting or irregular), with the reason.

use crate::growth::{fit_growth, GrowthFit, GrowthSettings};
use crate::kymograph::{wave_speed, Kymograph, WaveSpeed};
use crate::orientation::unwrap_nematic;
use crate::spectrum::{Pattern, PatternKind};
use crate::temporal::{behaviour, phase_lag, Behaviour};
use serde::Serialize;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum State {
    Stable,
    StationaryStripes,
    StationaryDiamonds,
    Oscillating,
    TravellingWave,
    Other,
}

impl State {
    pub const ALL: [State; 6] = [
        State::Stable,
        State::StationaryStripes,
        State::StationaryDiamonds,
        State::Oscillating,
        State::TravellingWave,
        State::Other,
    ];

    pub fn name(self) -> &'static str {
        match self {
            State::Stable => "stable",
            State::StationaryStripes => "stationary stripes",
            State::StationaryDiamonds => "stationary diamonds",
            State::Oscillating => "oscillating",
            State::TravellingWave => "travelling wave",
            State::Other => "other",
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
    pub travel_wavelengths: f64,
    pub max_phase_residual: f64,
    pub min_wave_coherence: f64,
    pub min_oscillation_amplitude: f64,
    pub steady_angle: f64,
    pub steady_amplitude: f64,
    pub still_decaying: f64,
}

impl Default for Thresholds {
    fn default() -> Self {
        Thresholds {
            analysed_fraction: 0.5,
            travel_wavelengths: 1.0,
            max_phase_residual: 0.5,
            min_wave_coherence: 0.3,
            min_oscillation_amplitude: 2f64.to_radians(),
            steady_angle: 3f64.to_radians(),
            steady_amplitude: 0.05,
            still_decaying: 0.05,
        }
    }
}

/// What the classifier reads of a run.
pub struct RunData<'a> {
    pub t: &'a [f64],
    pub w_rms: &'a [f64],
    /// `⟨ψ⟩(t)` and the structure-tensor `⟨φ⟩(t)`, wrapped (they are unwrapped here).
    pub psi_mean: &'a [f64],
    pub phi_w: &'a [f64],
    /// Kymographs of `w` and of the orientation along `z`.
    pub w_lines: &'a Kymograph,
    pub psi_lines: &'a Kymograph,
    /// The final frame's structure-factor pattern.
    pub pattern: &'a Pattern,
}

/// What kind of "other" a run is (display only; the state stays `Other`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum OtherKind {
    /// `ψ̄` or `φ̄` drifts steadily (a slow bulk rotation, NOTES.md).
    Drifting,
    /// Orientations steady, amplitude still changing (growth, coarsening).
    Evolving,
    Irregular,
}

impl OtherKind {
    pub fn name(self) -> &'static str {
        match self {
            OtherKind::Drifting => "drifting orientation",
            OtherKind::Evolving => "amplitude still evolving",
            OtherKind::Irregular => "irregular",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Classification {
    pub state: State,
    /// For `Other`: which kind.
    pub other: Option<OtherKind>,
    pub reason: String,
    pub growth: Option<GrowthFit>,
    pub psi: Behaviour,
    pub phi: Behaviour,
    /// The better of the two kymographs' waves.
    pub wave: Option<WaveSpeed>,
    /// Period and lag of `⟨φ⟩` behind `⟨ψ⟩` when oscillating.
    pub period: Option<f64>,
    pub lag: Option<f64>,
}

fn range(x: &[f64]) -> f64 {
    let (lo, hi) = x
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
    hi - lo
}

pub fn classify(d: &RunData, th: &Thresholds) -> Classification {
    let n = d.t.len();
    assert!(n >= 2, "a series of at least two rows expected");
    let growth = fit_growth(d.t, d.w_rms, &GrowthSettings::default());
    let (w0, w1) = (d.w_rms[0], d.w_rms[n - 1]);
    let start = ((1.0 - th.analysed_fraction) * n as f64).floor() as usize;
    let start = start.min(n - 2);
    let t = &d.t[start..];
    let psi = unwrap_nematic(d.psi_mean)[start..].to_vec();
    let phi = unwrap_nematic(d.phi_w)[start..].to_vec();
    let psi_b = behaviour(t, &psi, th.steady_angle);
    let phi_b = behaviour(t, &phi, th.steady_angle);
    let waves = [d.w_lines, d.psi_lines].map(|k| wave_speed(&k.since(t[0])));
    let wave = waves
        .iter()
        .flatten()
        .copied()
        .max_by(|a, b| a.travelled_wavelengths.total_cmp(&b.travelled_wavelengths));
    let mut out = Classification {
        state: State::Other,
        other: None,
        reason: String::new(),
        growth,
        psi: psi_b,
        phi: phi_b,
        wave,
        period: None,
        lag: None,
    };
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
    let travelling = waves.iter().flatten().find(|w| {
        w.travelled_wavelengths >= th.travel_wavelengths
            && w.phase_residual <= th.max_phase_residual
            && w.coherence >= th.min_wave_coherence
    });
    if let Some(w) = travelling {
        out.state = State::TravellingWave;
        out.reason = format!(
            "axial mode {} (wavelength {:.1}) moved {:.1} wavelengths at {:.3e} per time",
            w.mode, w.wavelength, w.travelled_wavelengths, w.speed
        );
        return out;
    }
    let oscillation = [psi_b, phi_b].into_iter().find_map(|b| match b {
        Behaviour::Oscillating(o) if o.amplitude >= th.min_oscillation_amplitude => Some(o),
        _ => None,
    });
    if let Some(o) = oscillation {
        out.state = State::Oscillating;
        out.period = Some(o.period);
        out.lag = Some(phase_lag(t, &psi, &phi, o.period));
        out.reason = format!(
            "{} cycles of period {:.1}, amplitude {:.1}°",
            o.cycles,
            o.period,
            o.amplitude.to_degrees()
        );
        return out;
    }
    let w_tail = &d.w_rms[start..];
    let w_steady = range(w_tail) <= th.steady_amplitude * w1.abs();
    let angles_steady = matches!(psi_b, Behaviour::Steady { .. }) && matches!(phi_b, Behaviour::Steady { .. });
    if w_steady && angles_steady {
        match d.pattern.kind {
            PatternKind::Diamonds => {
                out.state = State::StationaryDiamonds;
                out.reason = "steady; two mirror peaks ±φ in the structure factor".into();
            }
            PatternKind::Stripes => {
                out.state = State::StationaryStripes;
                out.reason = "steady; one peak pair in the structure factor".into();
            }
            PatternKind::Flat => out.reason = "steady but flat".into(),
        }
        return out;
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
        "{}: ⟨ψ⟩ changes by {:.1}°, ⟨φ⟩ by {:.1}°, rms w by {:.1} %",
        out.other.map_or("not steady", |k| k.name()),
        range(&psi).to_degrees(),
        range(&phi).to_degrees(),
        100.0 * range(w_tail) / w1.abs().max(f64::MIN_POSITIVE)
    );
    out
}
