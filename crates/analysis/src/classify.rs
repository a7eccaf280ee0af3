//! The state classifier, version 2: stable, stationary stripes,
//! stationary diamonds, oscillating, travelling wave, rotating, domain
//! mosaic, or other — each with the numbers that decided it.
//!
//! Decision order, each step one rule function tried in the order of
//! `RULES` (the first that decides names the state), with the thresholds of
//! [`Thresholds`] (each field documents its unit and reason; docs/classifier.md
//! has the same in prose):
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

/// Every number the rules decide by, with its unit and why it has the value
/// [`Thresholds::default`] gives (docs/classifier.md has the same in prose;
/// `crates/analysis/tests/synthetic.rs` and `tests/classifier_runs.rs` test
/// each rule at these values).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Thresholds {
    /// Fraction of the run, at its end, that the rules read (1). A half:
    /// late enough that the linear growth is over, long enough for a slow
    /// rotation or drift to show.
    pub analysed_fraction: f64,
    /// Stable when rms `w` still falls by more than this fraction over the
    /// window (1). 5 %: a saturated pattern's rms wanders by less.
    pub still_decaying: f64,
    /// A wave must have moved at least this many wavelengths (1). One: less
    /// cannot be told from a pattern that shifts once and stops.
    pub travel_wavelengths: f64,
    /// Rms residual of the phase about a straight line, per wavelength
    /// moved (rad). 0.5: a wave moves at a steady speed; a jerky shift of a
    /// standing pattern does not.
    pub max_phase_residual: f64,
    /// A line's wave must hold this fraction of the line's non-uniform power
    /// (1). 0.3: the travelling pair must be a main part of the texture.
    pub min_wave_coherence: f64,
    /// … and this fraction of all its power, the uniform part included (1).
    /// 0.1: a weak modulation riding on a director that turns as a whole is
    /// not a wave.
    pub min_wave_strength: f64,
    /// The 2-D reading's version of `min_wave_coherence`: the pair's share
    /// of the director's non-uniform power over all long waves (1).
    pub min_plane_wave_coherence: f64,
    /// Smallest swing of `ψ̄` or `φ̄` called an oscillation (rad). 5°: the
    /// steady states' angles wander by less than `steady_angle`.
    pub min_oscillation_amplitude: f64,
    /// Half-periods needed (count). 4, five crossings of the mean: two whole
    /// periods inside the run; a swing seen for less is "not settled by T",
    /// since a longer run may show it is something else.
    pub min_half_cycles: usize,
    /// Largest coefficient of variation of the half-periods (1). 0.35: an
    /// oscillation keeps its period; irregular swings do not.
    pub max_half_period_cv: f64,
    /// Largest trend between the first and last crossing, as a fraction of
    /// the peak-to-peak range (1). ½: a swing about a fixed mean, not a
    /// drift with wiggles.
    pub max_oscillation_trend: f64,
    /// Smallest turn of `ψ̄` over the window called a rotation (rad). 90°:
    /// half of a nematic's whole turn (a swing of wider range, Fig. 2b's
    /// ±50°, fails `max_rotation_residual`).
    pub min_rotation: f64,
    /// Rms residual of `ψ̄` about its straight line, as a fraction of the
    /// turn (1). ¼: a jerky but one-way rotation qualifies, a swing does not.
    pub max_rotation_residual: f64,
    /// `φ̄` follows a rotation when its mean rate is within this fraction of
    /// `ψ̄`'s (1). ½.
    pub follow_tolerance: f64,
    /// Smallest peak correlation of `φ̄`'s jerks with `ψ̄`'s for a lag to be
    /// reported (1). ½.
    pub min_lag_correlation: f64,
    /// Below this mean director uniformity `A = |⟨Q⟩|/⟨|Q|⟩` over the window
    /// a director is not one texture (1). 0.7: a uniform director, whatever
    /// its order, has `A = 1`, and the patterned states stay near it (Fig.
    /// 2a's diamonds end at 0.999).
    pub max_mosaic_uniformity: f64,
    /// `ψ̄` and `φ̄` are steady when they stay within this angle over the
    /// window (rad). 3°.
    pub steady_angle: f64,
    /// The pattern `w − ⟨w⟩` is still when it changes by at most this
    /// (relative, per unit time) between the last two frames (1/time).
    /// 3e-5: 3 % per 1000 time units.
    pub max_change_rate: f64,
    /// Diamonds need local windows that hold both mirror modes to carry at
    /// least this fraction of the pair (1). ½: two mirror modes in
    /// separate patches of the shell are stripes, not diamonds.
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

/// What every rule reads, computed once from the run: the analysed window
/// (the last `analysed_fraction`), the unwrapped angles, the behaviour of
/// each, the kymograph waves and the 2-D director wave.
struct Evidence<'r, 'a> {
    d: &'r RunData<'a>,
    th: &'r Thresholds,
    /// First row of the analysed window.
    start: usize,
    psi_all: Vec<f64>,
    phi_all: Vec<f64>,
    psi_b: Behaviour,
    phi_b: Behaviour,
    waves: Vec<LineWave>,
    plane: Option<PlaneWave>,
    uniformity_mean: f64,
    growth: Option<GrowthFit>,
}

impl Evidence<'_, '_> {
    fn t(&self) -> &[f64] {
        &self.d.t[self.start..]
    }

    fn psi(&self) -> &[f64] {
        &self.psi_all[self.start..]
    }

    fn phi(&self) -> &[f64] {
        &self.phi_all[self.start..]
    }
}

/// What a rule measured beyond its state and reason.
enum Finding {
    Nothing,
    /// The line whose wave decided (runs without 2-D modes).
    LineWave(LineWave),
    Oscillation {
        oscillation: Oscillation,
        lag: f64,
    },
    Rotation(RotationReading),
    Unsettled(OtherKind),
}

/// One rule's decision: the state, why (the numbers that decided it), and
/// what it measured.
struct Verdict {
    state: State,
    reason: String,
    finding: Finding,
}

impl Verdict {
    fn new(state: State, reason: String) -> Verdict {
        Verdict {
            state,
            reason,
            finding: Finding::Nothing,
        }
    }
}

type Rule = fn(&Evidence) -> Option<Verdict>;

/// The ladder, in order: the first rule that decides names the state
/// (docs/classifier.md describes each with its thresholds); a run no rule
/// decides is "not settled" ([`not_settled`]).
const RULES: [(&str, Rule); 8] = [
    ("stable", stable),
    ("travelling wave, read in 2-D", travelling_wave_2d),
    ("travelling wave, read along a line", travelling_wave_on_a_line),
    ("oscillating", oscillating),
    ("rotating", rotating),
    ("winding", winding),
    ("domain mosaic", domain_mosaic),
    ("stationary pattern", stationary_pattern),
];

/// The names of the rules in the order they are tried.
pub fn rule_names() -> [&'static str; RULES.len()] {
    RULES.map(|(name, _)| name)
}

pub fn classify(d: &RunData, th: &Thresholds) -> Classification {
    let n = d.t.len();
    assert!(n >= 2, "a series of at least two rows expected");
    let start = (((1.0 - th.analysed_fraction) * n as f64).floor() as usize).min(n - 2);
    let t0 = d.t[start];
    let psi_all = unwrap_nematic(d.psi_mean);
    let phi_all = unwrap_nematic(d.phi_w);
    let psi_b = behaviour(&d.t[start..], &psi_all[start..], th.steady_angle);
    let phi_b = behaviour(&d.t[start..], &phi_all[start..], th.steady_angle);
    let waves: Vec<LineWave> = d
        .lines
        .iter()
        .filter_map(|(line, k)| wave(&k.since(t0)).map(|wave| LineWave { line: *line, wave }))
        .collect();
    let a_window = &d.uniformity[start..];
    let ev = Evidence {
        d,
        th,
        start,
        psi_all,
        phi_all,
        psi_b,
        phi_b,
        plane: d.modes.and_then(|m| plane_wave(&m.since(t0))),
        uniformity_mean: a_window.iter().sum::<f64>() / a_window.len() as f64,
        waves,
        growth: fit_growth(d.t, d.w_rms, &GrowthSettings::default()),
    };
    let verdict = RULES
        .iter()
        .find_map(|(_, rule)| rule(&ev))
        .unwrap_or_else(|| not_settled(&ev));
    let mut out = Classification {
        state: verdict.state,
        other: None,
        reason: verdict.reason,
        growth: ev.growth,
        psi: ev.psi_b,
        phi: ev.phi_b,
        uniformity_final: d.uniformity[n - 1],
        uniformity_mean: ev.uniformity_mean,
        defects: d.defects,
        waves: ev.waves.clone(),
        wave: ev
            .waves
            .iter()
            .filter(|w| w.line.is_director())
            .max_by(|a, b| {
                a.wave
                    .dominant
                    .travelled_wavelengths
                    .total_cmp(&b.wave.dominant.travelled_wavelengths)
            })
            .copied(),
        plane_wave: ev.plane,
        winding: d.winding,
        oscillation: None,
        period: None,
        lag: None,
        rotation: None,
        local: d.local,
        change_rate: d.change_rate,
    };
    match verdict.finding {
        Finding::Nothing => {}
        Finding::LineWave(lw) => out.wave = Some(lw),
        Finding::Oscillation { oscillation, lag } => {
            out.oscillation = Some(oscillation);
            out.period = Some(oscillation.period);
            out.lag = Some(lag);
        }
        Finding::Rotation(r) => {
            out.lag = r.lag;
            out.rotation = Some(r);
        }
        Finding::Unsettled(kind) => out.other = Some(kind),
    }
    out
}

/// Rule 1: the perturbation dies away: rms `w` ends no higher than it started
/// and still falls by more than `still_decaying` over the window.
fn stable(ev: &Evidence) -> Option<Verdict> {
    let (d, th) = (ev.d, ev.th);
    let n = d.t.len();
    let (w0, w1, w_window) = (d.w_rms[0], d.w_rms[n - 1], d.w_rms[ev.start]);
    if !(w1 <= w0 && w1 < (1.0 - th.still_decaying) * w_window) {
        return None;
    }
    Some(Verdict::new(
        State::Stable,
        format!(
            "rms w fell from {w0:.3e} to {w1:.3e}, {:.0} % over the last {:.0} %{}",
            100.0 * (1.0 - w1 / w_window),
            100.0 * th.analysed_fraction,
            ev.growth.map_or(String::new(), |g| format!(
                "; fitted rate {:.3e} ± {:.1e}",
                g.rate, g.stderr
            ))
        ),
    ))
}

/// Rule 2: a director wave read from its 2-D long waves (the direction is the
/// wavevector's), when the run recorded them.
fn travelling_wave_2d(ev: &Evidence) -> Option<Verdict> {
    let p = ev.plane.filter(|p| travels_2d(p, ev.th))?;
    Some(Verdict::new(
        State::TravellingWave,
        format!(
            "a director wave {}: moved {:.1} wavelengths, {:.0} % of the director's non-uniform power",
            p.describe(),
            p.dominant.travelled_wavelengths,
            100.0 * p.coherence
        ),
    ))
}

/// Rule 2': without 2-D modes (formats 1–3), a director wave read along a line,
/// its direction that of the line.
fn travelling_wave_on_a_line(ev: &Evidence) -> Option<Verdict> {
    let lw = ev
        .waves
        .iter()
        .filter(|w| ev.d.modes.is_none() && w.line.is_director() && travels(&w.wave, ev.th))
        .max_by(|a, b| a.wave.coherence.total_cmp(&b.wave.coherence))?;
    let w = lw.wave;
    Some(Verdict {
        state: State::TravellingWave,
        reason: format!(
            "{}: mode {:+} (wavelength {:.1}) moved {:.1} wavelengths at {:+.3e} per time, {:.0} % of the line's power (direction from this line only: the run has no 2-D modes)",
            lw.line.name(),
            w.dominant.mode,
            w.wavelength,
            w.dominant.travelled_wavelengths,
            w.speed(),
            100.0 * w.coherence
        ),
        finding: Finding::LineWave(*lw),
    })
}

/// Rule 3: `ψ̄` or `φ̄` swings about a fixed mean, judged from saturation (rms
/// `w` first at half its analysed-window median) on, so that long periods
/// are measured.
fn oscillating(ev: &Evidence) -> Option<Verdict> {
    let (d, th) = (ev.d, ev.th);
    let n = d.t.len();
    let saturated_level = 0.5 * median(&d.w_rms[ev.start..]);
    let sat = d
        .w_rms
        .iter()
        .position(|&w| w >= saturated_level)
        .unwrap_or(0)
        .min(n - 2);
    let (ts, psi_s, phi_s) = (&d.t[sat..], &ev.psi_all[sat..], &ev.phi_all[sat..]);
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
    let o = swing(psi_s).or_else(|| swing(phi_s))?;
    let lag = phase_lag(ts, psi_s, phi_s, o.period);
    Some(Verdict {
        state: State::Oscillating,
        reason: format!(
            "{} cycles of period {:.0} about {:+.1}°, amplitude {:.1}°; ⟨φ⟩ lags ⟨ψ⟩ by {lag:.0}",
            o.cycles,
            o.period,
            o.mean.to_degrees(),
            o.amplitude.to_degrees()
        ),
        finding: Finding::Oscillation { oscillation: o, lag },
    })
}

/// Rule 4: `ψ̄` turns steadily by at least `min_rotation`; `φ̄` is read beside
/// it (its rate, and when it follows, its lag and mean offset).
fn rotating(ev: &Evidence) -> Option<Verdict> {
    let th = ev.th;
    let (t, psi, phi) = (ev.t(), ev.psi(), ev.phi());
    let r = rotation(t, psi, th.min_rotation, th.max_rotation_residual)?;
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
    Some(Verdict {
        state: State::Rotating,
        reason: format!(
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
            ev.uniformity_mean
        ),
        finding: Finding::Rotation(RotationReading {
            rate: r.rate,
            half_turn_period: r.half_turn_period,
            phi_rate,
            lag: lag.map(|l| l.0),
            lag_correlation: lag.map(|l| l.1),
            offset,
        }),
    })
}

/// Rule 5: a director wound round the cylinder without defects: its mean
/// vanishes, so `A` is small, but it is one smooth texture, not a mosaic.
fn winding(ev: &Evidence) -> Option<Verdict> {
    let d = ev.d;
    if !(ev.uniformity_mean < ev.th.max_mosaic_uniformity && d.defects.total() == 0 && d.winding.is_wound()) {
        return None;
    }
    Some(Verdict::new(
        State::Winding,
        format!(
            "the director turns {} half-turns along the axis and {} around the circumference, no disclinations (A = {:.2}){}",
            d.winding.m,
            d.winding.n,
            ev.uniformity_mean,
            ev.plane.map_or(String::new(), |p| format!(
                "; strongest long wave ({}, {}), {:.0} % of the non-uniform power, moved {:.1} wavelengths",
                p.dominant.m,
                p.dominant.n,
                100.0 * p.coherence,
                p.dominant.travelled_wavelengths
            ))
        ),
    ))
}

/// Rule 5': domains of different director separated by disclinations: low
/// uniformity with ±½ defects in the final frame.
fn domain_mosaic(ev: &Evidence) -> Option<Verdict> {
    let d = ev.d;
    if !(ev.uniformity_mean < ev.th.max_mosaic_uniformity && d.defects.total() > 0) {
        return None;
    }
    Some(Verdict::new(
        State::DomainMosaic,
        format!(
            "A = |⟨Q⟩|/⟨|Q|⟩ = {:.2} (mean over the window), {} + {} ±½ disclinations at the end",
            ev.uniformity_mean, d.defects.plus_half, d.defects.minus_half
        ),
    ))
}

/// Rule 6: orientations steady and the pattern still: diamonds when the final
/// frame's mirror pair is held together in local windows, stripes
/// otherwise; a flat field decides nothing.
fn stationary_pattern(ev: &Evidence) -> Option<Verdict> {
    let (d, th) = (ev.d, ev.th);
    let angles_steady = matches!(ev.psi_b, Behaviour::Steady { .. }) && matches!(ev.phi_b, Behaviour::Steady { .. });
    let still = d.change_rate.is_some_and(|r| r <= th.max_change_rate);
    if !(angles_steady && still) {
        return None;
    }
    let rate = d.change_rate.unwrap_or_default();
    match (d.pattern.kind, d.local) {
        (PatternKind::Diamonds, Some(l)) if l.two_mode_fraction >= th.min_two_mode_fraction => Some(Verdict::new(
            State::StationaryDiamonds,
            format!(
                "steady (w changes {:.2} % per 1000); mirror pair ±φ, both in windows holding {:.0} % of it",
                100.0 * rate * 1e3,
                100.0 * l.two_mode_fraction
            ),
        )),
        (PatternKind::Flat, _) => None,
        (kind, local) => Some(Verdict::new(
            State::StationaryStripes,
            format!(
                "steady (w changes {:.2} % per 1000); {}",
                100.0 * rate * 1e3,
                match (kind, local) {
                    (PatternKind::Diamonds, Some(l)) => format!(
                        "a global mirror pair, but windows holding both carry only {:.0} % of it",
                        100.0 * l.two_mode_fraction
                    ),
                    _ => "one peak pair in the band-limited structure factor".into(),
                }
            ),
        )),
    }
}

/// Rule 7: no rule decided: drifting, still evolving or irregular, with the
/// ranges that kept it from settling (and, for a smooth low-uniformity
/// texture, its strongest long wave).
fn not_settled(ev: &Evidence) -> Verdict {
    let d = ev.d;
    let drifting = |b: &Behaviour| matches!(b, Behaviour::Drifting { .. });
    let angles_steady = matches!(ev.psi_b, Behaviour::Steady { .. }) && matches!(ev.phi_b, Behaviour::Steady { .. });
    let kind = if drifting(&ev.psi_b) || drifting(&ev.phi_b) {
        OtherKind::Drifting
    } else if angles_steady {
        OtherKind::Evolving
    } else {
        OtherKind::Irregular
    };
    Verdict {
        state: State::Other,
        reason: format!(
            "{}: ⟨ψ⟩ changes by {:.1}°, ⟨φ⟩ by {:.1}°, w by {} per 1000{}",
            kind.name(),
            range(ev.psi()).to_degrees(),
            range(ev.phi()).to_degrees(),
            d.change_rate
                .map_or("an unknown amount".into(), |r| format!("{:.2} %", 100.0 * r * 1e3)),
            smooth_texture(ev)
        ),
        finding: Finding::Unsettled(kind),
    }
}

/// For an unsettled run of low uniformity without disclinations, what its
/// texture is: not a mosaic (no domains), not a winding (no net turn along
/// any line), but a smooth modulation of the director, named by its
/// strongest long wave.
fn smooth_texture(ev: &Evidence) -> String {
    if ev.uniformity_mean >= ev.th.max_mosaic_uniformity || ev.d.defects.total() > 0 {
        return String::new();
    }
    match ev.plane {
        Some(p) => format!(
            "; A = {:.2} without disclinations or a net winding: a smooth director modulation, strongest long wave ({}, ±{}) {}, {:.0} % of all the director's power",
            ev.uniformity_mean,
            p.dominant.m.abs(),
            p.dominant.n.abs(),
            p.motion(),
            100.0 * p.strength
        ),
        None => format!(
            "; A = {:.2} without disclinations or a net winding: a smooth director modulation",
            ev.uniformity_mean
        ),
    }
}
