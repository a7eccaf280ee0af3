//! Every analysis function on synthetic fields and series with a known answer.

use analysis::classify::{classify, RunData, State, Thresholds};
use analysis::growth::{fit_growth, GrowthSettings};
use analysis::kymograph::{orientation_kymograph, wave_speed, Kymograph};
use analysis::orientation::{mean_director_angle, nematic_difference, unwrap_nematic, wrap_half_turn};
use analysis::spectrum::{pattern, structure_factor, Pattern, PatternKind, PatternThresholds};
use analysis::temporal::{behaviour, oscillation, phase_lag, Behaviour};
use analysis::Plane;
use std::f64::consts::PI;

const R: f64 = 100.0;

fn plane() -> Plane {
    Plane {
        nz: 64,
        ns: 128,
        lz: 160.0,
        ls: 2.0 * PI * R,
    }
}

/// `Σ a cos(2π m z/lz + n s/R + phase)` on the plane's grid.
fn modes(p: Plane, list: &[(f64, i64, i64)]) -> Vec<f64> {
    let mut w = vec![0.0; p.len()];
    for i in 0..p.nz {
        for j in 0..p.ns {
            let z = i as f64 * p.lz / p.nz as f64;
            let s = j as f64 * p.ls / p.ns as f64;
            w[i * p.ns + j] = list
                .iter()
                .map(|&(a, m, n)| a * (2.0 * PI * m as f64 * z / p.lz + n as f64 * s / R + 0.3).cos())
                .sum();
        }
    }
    w
}

#[test]
fn mean_director_angle_is_that_of_the_mean_tensor() {
    let psi = 30f64.to_radians();
    let q1 = vec![(2.0 * psi).cos() / 2f64.sqrt(); 10];
    let q2 = vec![(2.0 * psi).sin() / 2f64.sqrt(); 10];
    assert!((mean_director_angle(&q1, &q2) - psi).abs() < 1e-14);
    // Half at +89°, half at −89°: the mean tensor is at 90°, the mean of
    // the angles would be 0°.
    let (a, b) = (89f64.to_radians(), -89f64.to_radians());
    let q1 = [(2.0 * a).cos(), (2.0 * b).cos()];
    let q2 = [(2.0 * a).sin(), (2.0 * b).sin()];
    let m = mean_director_angle(&q1, &q2);
    assert!(nematic_difference(m, PI / 2.0).abs() < 1e-12, "{}", m.to_degrees());
}

#[test]
fn unwrapping_recovers_a_rotation_through_many_half_turns() {
    let truth: Vec<f64> = (0..400).map(|k| 0.3 - 0.05 * k as f64).collect();
    let wrapped: Vec<f64> = truth.iter().map(|&a| wrap_half_turn(a)).collect();
    assert!(wrapped.iter().all(|a| a.abs() <= PI / 2.0));
    let un = unwrap_nematic(&wrapped);
    for (u, t) in un.iter().zip(&truth) {
        assert!((u - t).abs() < 1e-12);
    }
}

#[test]
fn stripes_give_one_peak_with_the_right_wavelength_and_angle() {
    let p = plane();
    let w = modes(p, &[(0.1, 3, 5)]);
    let sf = structure_factor(p, &w);
    let peaks = sf.peaks(1e-3);
    assert_eq!(peaks.len(), 1, "{peaks:?}");
    let pk = peaks[0];
    assert_eq!((pk.m, pk.n), (3, 5));
    let (kz, ks) = (2.0 * PI * 3.0 / p.lz, 5.0 / R);
    assert!((pk.wavelength - 2.0 * PI / kz.hypot(ks)).abs() < 1e-9);
    assert!((pk.phi - (ks / kz).atan()).abs() < 1e-12);
    assert!((pk.weight - 1.0).abs() < 1e-9);
    // The normalisation: total power = variance = a²/2.
    assert!((sf.total() - 0.005).abs() < 1e-12);
    assert_eq!(pattern(&sf, &PatternThresholds::default()).kind, PatternKind::Stripes);
}

#[test]
fn two_mirror_pairs_are_diamonds_and_other_pairs_are_not() {
    let p = plane();
    let th = PatternThresholds::default();
    let diamonds = pattern(&structure_factor(p, &modes(p, &[(0.1, 3, 5), (0.08, 3, -5)])), &th);
    assert_eq!(diamonds.kind, PatternKind::Diamonds);
    let partner = diamonds.partner.expect("a partner");
    assert_eq!((partner.m, partner.n), (3, -5));
    // Too weak a mirror: stripes.
    let weak = pattern(&structure_factor(p, &modes(p, &[(0.1, 3, 5), (0.03, 3, -5)])), &th);
    assert_eq!(weak.kind, PatternKind::Stripes);
    // Not a mirror (another angle): stripes.
    let other = pattern(&structure_factor(p, &modes(p, &[(0.1, 3, 5), (0.09, 6, -1)])), &th);
    assert_eq!(other.kind, PatternKind::Stripes);
    // Axial and circumferential stripes are their own mirrors.
    let cross = pattern(&structure_factor(p, &modes(p, &[(0.1, 4, 0), (0.1, 0, 20)])), &th);
    assert_eq!(cross.kind, PatternKind::Stripes);
    let flat = pattern(&structure_factor(p, &vec![0.2; p.len()]), &th);
    assert_eq!(flat.kind, PatternKind::Flat);
}

#[test]
fn growth_fit_finds_the_exponential_phase_before_saturation() {
    // A decaying transient, then growth at 0.012, then a plateau (logistic).
    let t: Vec<f64> = (0..300).map(|k| 10.0 * k as f64).collect();
    let a: Vec<f64> = t
        .iter()
        .map(|&t| {
            let grow = 1e-5 * (0.012 * t).exp() / (1.0 + 1e-5 * ((0.012 * t).exp() - 1.0) / 0.3);
            grow + 1e-3 * (-0.05 * t).exp()
        })
        .collect();
    let f = fit_growth(&t, &a, &GrowthSettings::default()).expect("a fit");
    assert!((f.rate - 0.012).abs() < 3e-4, "{f:?}");
    assert!(f.t_start >= 100.0 && f.t_end <= 800.0, "{f:?}");
    assert!(f.stderr < 1e-4, "{f:?}");
    // A pure decay keeps every sample.
    let d: Vec<f64> = t.iter().map(|&t| 2.0 * (-0.004 * t).exp()).collect();
    let f = fit_growth(&t, &d, &GrowthSettings::default()).expect("a fit");
    assert!((f.rate + 0.004).abs() < 1e-12 && f.points == t.len(), "{f:?}");
    // From noise, a long decay of the fast modes hides a slow growth that
    // only shows at the end: the asymptotic (latest) regime decides.
    let t2: Vec<f64> = (0..200).map(|k| 100.0 * k as f64).collect();
    let a2: Vec<f64> = t2
        .iter()
        .map(|&t| 1e-3 * (-1e-3 * t).exp() + 2e-10 * (3e-4 * t).exp())
        .collect();
    let f = fit_growth(&t2, &a2, &GrowthSettings::default()).expect("a fit");
    assert!((f.rate - 3e-4).abs() < 3e-5 && f.t_end == *t2.last().unwrap(), "{f:?}");
    // Pure noise has no straight window.
    let noise: Vec<f64> = (0..300)
        .map(|k| 1.0 + 0.5 * ((k * 7919 % 101) as f64 / 101.0))
        .collect();
    assert!(fit_growth(&t, &noise, &GrowthSettings::default()).is_none());
}

#[test]
fn oscillation_period_amplitude_and_lag() {
    let t: Vec<f64> = (0..1000).map(|k| 5.0 * k as f64).collect();
    let (period, lag) = (310.0, 42.0);
    let w = 2.0 * PI / period;
    let x: Vec<f64> = t
        .iter()
        .map(|&t| 0.7 + 0.2 * (w * t).sin() + 0.01 * (t * 1.7).sin())
        .collect();
    let y: Vec<f64> = t.iter().map(|&t| -0.1 + 0.05 * (w * (t - lag)).sin()).collect();
    let o = oscillation(&t, &x, 2, 0.25).expect("an oscillation");
    assert!((o.period - period).abs() < 0.01 * period, "{o:?}");
    assert!((o.amplitude - 0.2).abs() < 0.015, "{o:?}");
    assert!((phase_lag(&t, &x, &y, period) - lag).abs() < 0.5);
    assert!((phase_lag(&t, &y, &x, period) + lag).abs() < 0.5);
    assert!(matches!(behaviour(&t, &x, 0.01), Behaviour::Oscillating(_)));
    assert!(matches!(
        behaviour(&t, &vec![0.3; t.len()], 0.01),
        Behaviour::Steady { .. }
    ));
    let drift: Vec<f64> = t.iter().map(|&t| 1e-4 * t + 0.001 * (t * 0.37).sin()).collect();
    match behaviour(&t, &drift, 0.01) {
        Behaviour::Drifting { rate } => assert!((rate - 1e-4).abs() < 1e-6),
        b => panic!("{b:?}"),
    }
    // One and a half cycles are not an oscillation.
    let short: Vec<f64> = t.iter().map(|&t| (t / 5000.0 * 3.0 * PI).sin()).collect();
    assert!(oscillation(&t, &short, 2, 0.25).is_none());
}

fn travelling_kymograph(speed: f64, mode: usize, nz: usize, lz: f64, t: &[f64]) -> Kymograph {
    let k = 2.0 * PI * mode as f64 / lz;
    let mut values = vec![];
    for &ti in t {
        values.extend((0..nz).map(|i| (k * (i as f64 * lz / nz as f64 - speed * ti)).cos()));
    }
    Kymograph {
        t: t.to_vec(),
        lz,
        nz,
        values,
    }
}

#[test]
fn wave_speed_of_travelling_and_standing_waves() {
    let t: Vec<f64> = (0..200).map(|k| 10.0 * k as f64).collect();
    for speed in [0.05, -0.02] {
        let w = wave_speed(&travelling_kymograph(speed, 3, 96, 192.0, &t)).expect("a wave");
        assert_eq!(w.mode, 3);
        assert!((w.speed - speed).abs() < 1e-9 * speed.abs().max(1.0), "{w:?}");
        assert!((w.travelled_wavelengths - speed.abs() * 1990.0 / 64.0).abs() < 1e-6);
        assert!(w.phase_residual < 1e-9 && (w.coherence - 1.0).abs() < 1e-9);
    }
    let standing = Kymograph {
        t: t.clone(),
        lz: 192.0,
        nz: 96,
        values: t
            .iter()
            .flat_map(|&ti| {
                (0..96).map(move |i| (2.0 * PI * 2.0 * i as f64 / 96.0).cos() * (1.0 + 0.5 * (ti * 0.01).cos()))
            })
            .collect(),
    };
    let w = wave_speed(&standing).expect("a mode");
    assert!(w.speed.abs() < 1e-12 && w.travelled_wavelengths < 1e-9, "{w:?}");
}

#[test]
fn orientation_kymograph_is_the_director_angle() {
    let psi: [f64; 3] = [0.2, -1.0, 1.5];
    let q1: Vec<f64> = psi.iter().map(|p| (2.0 * p).cos()).collect();
    let q2: Vec<f64> = psi.iter().map(|p| (2.0 * p).sin()).collect();
    let k = orientation_kymograph(&[0.0], 3.0, 3, &q1, &q2);
    for (a, b) in k.values.iter().zip(psi) {
        assert!((a - b).abs() < 1e-12);
    }
}

struct Synthetic {
    t: Vec<f64>,
    w_rms: Vec<f64>,
    psi: Vec<f64>,
    phi: Vec<f64>,
    w_lines: Kymograph,
    psi_lines: Kymograph,
    pattern: Pattern,
}

impl Synthetic {
    /// Grows from 1e-3 and saturates at 0.3; steady angles 45° and −44°;
    /// stationary stripes on the lines.
    fn new() -> Synthetic {
        let t: Vec<f64> = (0..=500).map(|k| 20.0 * k as f64).collect();
        let w_rms = t
            .iter()
            .map(|&t| 1e-3 * (0.01 * t).exp() / (1.0 + 1e-3 * ((0.01 * t).exp() - 1.0) / 0.3))
            .collect();
        let p = plane();
        let pattern = pattern(
            &structure_factor(p, &modes(p, &[(0.1, 3, 5)])),
            &PatternThresholds::default(),
        );
        let still = travelling_kymograph(0.0, 3, 64, 160.0, &t);
        Synthetic {
            psi: vec![45f64.to_radians(); t.len()],
            phi: vec![(-44f64).to_radians(); t.len()],
            w_lines: still.clone(),
            psi_lines: still,
            t,
            w_rms,
            pattern,
        }
    }

    fn classify(&self) -> State {
        classify(
            &RunData {
                t: &self.t,
                w_rms: &self.w_rms,
                psi_mean: &self.psi,
                phi_w: &self.phi,
                w_lines: &self.w_lines,
                psi_lines: &self.psi_lines,
                pattern: &self.pattern,
            },
            &Thresholds::default(),
        )
        .state
    }
}

#[test]
fn classifier_names_each_state_from_its_signature() {
    let base = Synthetic::new();
    assert_eq!(base.classify(), State::StationaryStripes);

    let mut s = Synthetic::new();
    s.w_rms = s.t.iter().map(|&t| 1e-3 * (-0.002 * t).exp()).collect();
    assert_eq!(s.classify(), State::Stable);
    // A seeded pattern that shrinks to a finite steady amplitude is alive.
    let mut s = Synthetic::new();
    s.w_rms = s.t.iter().map(|&t| 0.2 + 0.1 * (-0.002 * t).exp()).collect();
    assert_eq!(s.classify(), State::StationaryStripes);

    let mut s = Synthetic::new();
    let p = plane();
    s.pattern = pattern(
        &structure_factor(p, &modes(p, &[(0.1, 3, 5), (0.09, 3, -5)])),
        &PatternThresholds::default(),
    );
    assert_eq!(s.classify(), State::StationaryDiamonds);

    let mut s = Synthetic::new();
    s.psi =
        s.t.iter()
            .map(|&t| wrap_half_turn((45.0 + 20.0 * (t / 200.0).sin()).to_radians()))
            .collect();
    s.phi =
        s.t.iter()
            .map(|&t| wrap_half_turn((-44.0 + 15.0 * ((t - 100.0) / 200.0).sin()).to_radians()))
            .collect();
    assert_eq!(s.classify(), State::Oscillating);

    let mut s = Synthetic::new();
    s.w_lines = travelling_kymograph(0.05, 3, 64, 160.0, &s.t);
    assert_eq!(s.classify(), State::TravellingWave);

    // A slow bulk rotation (NOTES.md, λ = −0.05): neither steady nor periodic.
    let mut s = Synthetic::new();
    s.psi =
        s.t.iter()
            .map(|&t| wrap_half_turn((45.0 - 0.01 * t).to_radians()))
            .collect();
    assert_eq!(s.classify(), State::Other);
}

#[test]
fn classification_codes_are_distinct_and_stable() {
    let codes: Vec<usize> = State::ALL.iter().map(|s| s.code()).collect();
    assert_eq!(codes, vec![0, 1, 2, 3, 4, 5]);
}
