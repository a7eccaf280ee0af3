//! Every analysis function on synthetic fields and series with a known answer.

use analysis::classify::{classify, Classification, LineKind, RunData, State, Thresholds};
use analysis::director_waves::{plane_wave, Direction, ModeSeries};
use analysis::growth::{fit_growth, GrowthSettings};
use analysis::kymograph::{director_kymograph, orientation_kymograph, wave, ComplexKymograph};
use analysis::local::{mirror_modes, LocalModes, LocalThresholds};
use analysis::orientation::{
    defects, mean_director_angle, nematic_difference, uniformity, unwrap_nematic, winding, wrap_half_turn, Defects,
    Winding,
};
use analysis::spectrum::{pattern, structure_factor, Band, Pattern, PatternKind, PatternThresholds};
use analysis::temporal::{behaviour, cross_lag, oscillation_about_mean, phase_lag, rotation, Behaviour};
use analysis::Plane;
use rustfft::num_complex::Complex64;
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
    // A lattice distorted by the quantised axial modes of a short domain
    // ((3, 5) at +23°, (2, −5) at −32.5°, wavelengths 49 and 67) is still a
    // mirror pair; one much further from the mirror angle is not.
    let distorted = pattern(&structure_factor(p, &modes(p, &[(0.1, 3, 5), (0.09, 2, -5)])), &th);
    assert_eq!(distorted.kind, PatternKind::Diamonds);
    let skewed = pattern(&structure_factor(p, &modes(p, &[(0.1, 3, 5), (0.09, 1, -5)])), &th);
    assert_eq!(skewed.kind, PatternKind::Stripes);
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
    let o = oscillation_about_mean(&t, &x, 3, 0.35, 0.5).expect("an oscillation");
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
    // One cycle is not an oscillation.
    let short: Vec<f64> = t.iter().map(|&t| (t / 5000.0 * 2.0 * PI).sin()).collect();
    assert!(oscillation_about_mean(&t, &short, 3, 0.35, 0.5).is_none());
}

#[test]
fn the_band_keeps_pattern_wavelengths_and_drops_domain_scale_ones() {
    let p = plane();
    // A domain-scale wave (n = 1: wavelength 2πR = 628) with four times the
    // variance of a pattern mode (wavelength ≈ 30).
    let w = modes(p, &[(0.2, 0, 1), (0.1, 3, 5)]);
    let sf = structure_factor(p, &w);
    let th = PatternThresholds::default();
    assert_eq!(pattern(&sf, &th).primary.map(|k| (k.m, k.n)), Some((0, 1)));
    let band = Band::around_classical(34.56);
    let limited = sf.band_limited(band);
    let pk = pattern(&limited, &th).primary.expect("a peak in the band");
    assert_eq!((pk.m, pk.n), (3, 5));
    assert!((pk.weight - 1.0).abs() < 1e-9, "the weight is a share of the band");
    assert!((limited.total() / sf.total() - 0.2).abs() < 1e-9);
    assert!(band.contains(46.0) && band.contains(16.0) && !band.contains(138.0));
}

/// A plane large enough for several windows of 3.5 wavelengths.
fn big_plane() -> Plane {
    Plane {
        nz: 128,
        ns: 256,
        lz: 256.0,
        ls: 2.0 * PI * R,
    }
}

fn mirror_test(w: &[f64], p: Plane) -> (Pattern, Option<LocalModes>) {
    let th = PatternThresholds::default();
    let pat = pattern(&structure_factor(p, w), &th);
    let local = match (pat.primary, pat.partner) {
        (Some(a), Some(b)) => Some(mirror_modes(p, w, &a, &b, &LocalThresholds::default())),
        _ => None,
    };
    (pat, local)
}

#[test]
fn a_diamond_lattice_holds_both_mirror_modes_in_every_window() {
    let p = big_plane();
    // (m, n) = (8, ±10): wavelength 27, φ = ±26.5°.
    let w = modes(p, &[(0.1, 8, 10), (0.09, 8, -10)]);
    let (pat, local) = mirror_test(&w, p);
    assert_eq!(pat.kind, PatternKind::Diamonds);
    let l = local.expect("a mirror pair");
    assert!(l.windows >= 16, "{l:?}");
    assert!(l.two_mode_fraction > 0.99 && l.median_ratio > 0.6, "{l:?}");
}

#[test]
fn a_mosaic_of_single_helices_has_the_global_pair_but_not_the_local_one() {
    let p = big_plane();
    let (a, b) = (modes(p, &[(0.1, 8, 10)]), modes(p, &[(0.1, 8, -10)]));
    // Left and right halves of the circumference: opposite handedness.
    let w: Vec<f64> = (0..p.len())
        .map(|k| if (k % p.ns) < p.ns / 2 { a[k] } else { b[k] })
        .collect();
    let (pat, local) = mirror_test(&w, p);
    assert_eq!(pat.kind, PatternKind::Diamonds, "globally the pair is there");
    let l = local.expect("a mirror pair");
    assert!(l.two_mode_fraction < 0.4, "{l:?}");
    assert!(l.median_ratio < 0.05, "{l:?}");
    // Axial rings are their own mirror: no local test.
    let rings = modes(p, &[(0.1, 8, 0)]);
    assert!(mirror_test(&rings, p).1.is_none());
}

/// `Q` of a director field `ψ(i, j)` with order ½ (`|q| = ½`).
fn director_field(p: Plane, psi: impl Fn(f64, f64) -> f64) -> (Vec<f64>, Vec<f64>) {
    let mut q1 = vec![0.0; p.len()];
    let mut q2 = vec![0.0; p.len()];
    for i in 0..p.nz {
        for j in 0..p.ns {
            let a = psi(i as f64, j as f64);
            q1[i * p.ns + j] = 0.5 * (2.0 * a).cos();
            q2[i * p.ns + j] = 0.5 * (2.0 * a).sin();
        }
    }
    (q1, q2)
}

#[test]
fn a_pair_of_half_disclinations_is_counted_and_uniformity_falls() {
    let p = Plane {
        nz: 40,
        ns: 80,
        lz: 40.0,
        ls: 80.0,
    };
    let (uq1, uq2) = director_field(p, |_, _| 0.4);
    assert_eq!(defects(p.nz, p.ns, &uq1, &uq2), Defects::default());
    assert!((uniformity(&uq1, &uq2) - 1.0).abs() < 1e-12);
    // +½ at (20.5, 35.5) and −½ at (20.5, 45.5): ψ = ½(θ₊ − θ₋), which
    // tends to 0 far from the pair, so the periodic wrap adds no winding.
    let (q1, q2) = director_field(p, |i, j| {
        let t1 = (i - 20.5).atan2(j - 35.5);
        let t2 = (i - 20.5).atan2(j - 45.5);
        0.5 * (t1 - t2)
    });
    let d = defects(p.nz, p.ns, &q1, &q2);
    assert_eq!(
        d,
        Defects {
            plus_half: 1,
            minus_half: 1
        }
    );
    // Swapping the two swaps the signs.
    let (r1, r2) = director_field(p, |i, j| {
        0.5 * ((i - 20.5).atan2(j - 45.5) - (i - 20.5).atan2(j - 35.5))
    });
    assert_eq!(defects(p.nz, p.ns, &r1, &r2), d);
    // A close pair disturbs the director only locally.
    let a = uniformity(&q1, &q2);
    assert!(a > 0.5 && a < 0.99, "{a}");
    // Two domains at ±45° have no mean tensor.
    let (dq1, dq2) = director_field(p, |i, _| if i < 20.0 { PI / 4.0 } else { -PI / 4.0 });
    assert!(uniformity(&dq1, &dq2) < 1e-12);
}

#[test]
fn oscillation_about_a_fixed_mean_measures_long_periods() {
    let t: Vec<f64> = (0..=3000).map(|k| 100.0 * k as f64).collect();
    let span = 300_000.0;
    // 2.8 cycles of period 107 000 about 5°, amplitude 45°, after a
    // plateau: the Fig. 2b signature.
    let x: Vec<f64> = t
        .iter()
        .map(|&t| {
            if t < 20_000.0 {
                90f64.to_radians()
            } else {
                (5.0 + 45.0 * (2.0 * PI * (t - 20_000.0) / 107_000.0 + PI / 2.0).cos()).to_radians()
            }
        })
        .collect();
    let o = oscillation_about_mean(&t, &x, 3, 0.35, 0.5).expect("an oscillation");
    assert!((o.period - 107_000.0).abs() < 0.05 * 107_000.0, "{o:?}");
    assert!((o.amplitude.to_degrees() - 45.0).abs() < 2.0, "{o:?}");
    // A rotation or a drift is not an oscillation about a fixed mean.
    let turn: Vec<f64> = t
        .iter()
        .map(|&t| 2.0 * PI * t / span + 0.3 * (t / 5000.0).sin())
        .collect();
    assert!(oscillation_about_mean(&t, &turn, 3, 0.35, 0.5).is_none());
    // Once round is not enough to call it periodic.
    let once: Vec<f64> = t.iter().map(|&t| (2.0 * PI * t / span).sin()).collect();
    assert!(oscillation_about_mean(&t, &once, 3, 0.35, 0.5).is_none());
}

/// The classifier's oscillation needs two whole periods inside the run
/// between its first and last crossing of the mean
/// (`Thresholds::min_half_cycles` = 4, five crossings): 2.2 periods of a
/// clean swing are not yet an oscillation, 2.7 are.
#[test]
fn an_oscillation_needs_two_whole_periods() {
    let th = analysis::classify::Thresholds::default();
    let t: Vec<f64> = (0..=2500).map(|k| 100.0 * k as f64).collect();
    let swing = |periods: f64| -> Vec<f64> {
        let period = 250_000.0 / periods;
        t.iter()
            .map(|&t| (45.0 * (2.0 * PI * t / period + 0.3).sin()).to_radians())
            .collect()
    };
    let osc = |x: &[f64]| {
        oscillation_about_mean(
            &t,
            x,
            th.min_half_cycles,
            th.max_half_period_cv,
            th.max_oscillation_trend,
        )
    };
    assert!(osc(&swing(2.2)).is_none(), "{:?}", osc(&swing(2.2)));
    let o = osc(&swing(2.7)).expect("two periods and more");
    assert!((o.period - 250_000.0 / 2.7).abs() < 0.05 * o.period, "{o:?}");
}

#[test]
fn a_jerky_rotation_is_a_rotation_and_a_swing_is_not() {
    let t: Vec<f64> = (0..=1500).map(|k| 50.0 * k as f64).collect();
    let rate = 74f64.to_radians() / 1e4;
    // Steps: fast and slow phases every 5000.
    let psi: Vec<f64> = t
        .iter()
        .map(|&t| rate * t + 0.3 * (2.0 * PI * t / 5000.0).sin())
        .collect();
    let r = rotation(&t, &psi, PI / 2.0, 0.25).expect("a rotation");
    assert!((r.rate - rate).abs() < 0.02 * rate, "{r:?}");
    assert!((r.half_turn_period - PI / rate).abs() < 0.03 * PI / rate);
    let swing: Vec<f64> = t.iter().map(|&t| 0.8 * (2.0 * PI * t / 40_000.0).sin()).collect();
    assert!(rotation(&t, &swing, PI / 2.0, 0.25).is_none());
    // The deformation following 600 behind, with its own offset.
    let phi: Vec<f64> = t
        .iter()
        .map(|&t| 1.0 + rate * (t - 600.0) + 0.3 * (2.0 * PI * (t - 600.0) / 5000.0).sin())
        .collect();
    let (lag, c) = cross_lag(&t, &psi, &phi, 2500.0, 0.5).expect("a lag");
    assert!((lag - 600.0).abs() <= 50.0 && c > 0.95, "{lag} {c}");
    let (back, _) = cross_lag(&t, &phi, &psi, 2500.0, 0.5).expect("a lag");
    assert!((back + 600.0).abs() <= 50.0, "{back}");
}

fn complex_lines(t: &[f64], n: usize, length: f64, f: impl Fn(f64, f64) -> Complex64) -> ComplexKymograph {
    ComplexKymograph {
        t: t.to_vec(),
        length,
        n,
        values: t
            .iter()
            .flat_map(|&ti| {
                (0..n)
                    .map(move |i| i as f64 * length / n as f64)
                    .map(|x| (ti, x))
                    .collect::<Vec<_>>()
            })
            .map(|(ti, x)| f(x, ti))
            .collect(),
    }
}

#[test]
fn a_travelling_pattern_moves_both_components_the_same_way() {
    let t: Vec<f64> = (0..300).map(|k| 50.0 * k as f64).collect();
    let (n, length) = (128, 2.0 * PI * R);
    let k = 2.0 * PI / length;
    // A director swinging ±50° around the circumference, travelling at 0.03
    // (the wave seen from disordered starts, docs/findings.md).
    let w = wave(&complex_lines(&t, n, length, |x, t| {
        let psi = 0.3 + 50f64.to_radians() * (k * (x - 0.03 * t)).cos();
        Complex64::from_polar(1.0, 2.0 * psi)
    }))
    .expect("a mode");
    assert!(w.travelling && w.dominant.mode.abs() == 1, "{w:?}");
    assert!(
        (w.speed() - 0.03).abs() < 1e-9 && (w.partner.speed - 0.03).abs() < 1e-9,
        "{w:?}"
    );
    assert!((w.dominant.travelled_wavelengths - 0.03 * 14_950.0 / length).abs() < 1e-6);
    // A uniform rotation under a fixed modulation: ±m at opposite speeds.
    let r = wave(&complex_lines(&t, n, length, |x, t| {
        Complex64::from_polar(1.0, 2e-3 * t) * (1.0 + 0.3 * (3.0 * k * x).cos())
    }))
    .expect("a mode");
    assert!(!r.travelling && r.dominant.speed * r.partner.speed < 0.0, "{r:?}");
    assert_eq!(r.dominant.mode.abs(), 3);
    // One-sided: a twisted director turning uniformly is a travelling wave.
    let one = wave(&complex_lines(&t, n, length, |x, t| {
        Complex64::from_polar(1.0, 2.0 * k * x - 1e-3 * t)
    }))
    .expect("a mode");
    assert!(
        one.travelling && one.partner.share < 1e-20 && one.dominant.mode == 2,
        "{one:?}"
    );
    assert!((one.speed() - 1e-3 / (2.0 * k)).abs() < 1e-12);
    // A real travelling cosine (w) travels; a standing one does not move.
    let real = wave(&complex_lines(&t, n, length, |x, t| {
        (4.0 * k * (x + 0.02 * t)).cos().into()
    }))
    .expect("a mode");
    assert!(real.travelling && (real.speed() + 0.02).abs() < 1e-9, "{real:?}");
    let standing = wave(&complex_lines(&t, n, length, |x, t| {
        ((4.0 * k * x).cos() * (1.0 + 0.5 * (t * 0.01).cos())).into()
    }))
    .expect("a mode");
    assert!(standing.dominant.travelled_wavelengths < 1e-9, "{standing:?}");
}

#[test]
fn director_lines_are_e_to_the_2_i_psi() {
    let psi: [f64; 3] = [0.2, -1.0, 1.5];
    let q1: Vec<f64> = psi.iter().map(|p| 0.3 * (2.0 * p).cos()).collect();
    let q2: Vec<f64> = psi.iter().map(|p| 0.3 * (2.0 * p).sin()).collect();
    let k = orientation_kymograph(&[0.0], 3.0, 3, &q1, &q2);
    let c = director_kymograph(&[0.0], 3.0, 3, &q1, &q2);
    for ((a, z), b) in k.values.iter().zip(&c.values).zip(psi) {
        assert!((a - b).abs() < 1e-12);
        assert!((z - Complex64::from_polar(1.0, 2.0 * b)).norm() < 1e-12);
    }
}

/// A run's classifier inputs, steady stripes unless changed.
struct Synthetic {
    t: Vec<f64>,
    w_rms: Vec<f64>,
    psi: Vec<f64>,
    phi: Vec<f64>,
    uniformity: Vec<f64>,
    director_z: ComplexKymograph,
    director_s: ComplexKymograph,
    pattern: Pattern,
    local: Option<LocalModes>,
    change_rate: Option<f64>,
    modes: Option<Modes>,
    defects: Defects,
    winding: Winding,
}

impl Synthetic {
    /// Grows from 1e-3 and saturates at 0.3; steady angles 45° and −44°;
    /// a uniform director, still lines, stripes that no longer change.
    fn new() -> Synthetic {
        let t: Vec<f64> = (0..=1500).map(|k| 200.0 * k as f64).collect();
        let w_rms = t
            .iter()
            .map(|&t| 1e-3 * (0.002 * t).exp() / (1.0 + 1e-3 * ((0.002 * t).exp() - 1.0) / 0.3))
            .collect();
        let p = plane();
        let pattern = pattern(
            &structure_factor(p, &modes(p, &[(0.1, 3, 5)])),
            &PatternThresholds::default(),
        );
        let still = complex_lines(&t, 64, 160.0, |x, _| Complex64::from_polar(1.0, 0.1 * (0.1 * x).cos()));
        Synthetic {
            psi: vec![45f64.to_radians(); t.len()],
            phi: vec![(-44f64).to_radians(); t.len()],
            uniformity: vec![0.99; t.len()],
            director_z: still.clone(),
            director_s: still,
            t,
            w_rms,
            pattern,
            local: None,
            change_rate: Some(1e-6),
            modes: None,
            defects: Defects::default(),
            winding: Winding::default(),
        }
    }

    fn run(&self) -> Classification {
        classify(
            &RunData {
                t: &self.t,
                w_rms: &self.w_rms,
                psi_mean: &self.psi,
                phi_w: &self.phi,
                uniformity: &self.uniformity,
                lines: vec![
                    (LineKind::DirectorAlongZ, &self.director_z),
                    (LineKind::DirectorAlongS, &self.director_s),
                ],
                modes: self.modes.as_ref().map(Modes::series),
                winding: self.winding,
                pattern: &self.pattern,
                local: self.local,
                defects: self.defects,
                change_rate: self.change_rate,
            },
            &Thresholds::default(),
        )
    }

    fn classify(&self) -> State {
        self.run().state
    }
}

#[test]
fn classifier_names_each_state_from_its_signature() {
    let base = Synthetic::new();
    assert_eq!(base.classify(), State::StationaryStripes);

    let mut s = Synthetic::new();
    s.w_rms = s.t.iter().map(|&t| 1e-3 * (-2e-4 * t).exp()).collect();
    assert_eq!(s.classify(), State::Stable);
    // A seeded pattern that shrinks to a finite steady amplitude is alive.
    let mut s = Synthetic::new();
    s.w_rms = s.t.iter().map(|&t| 0.2 + 0.1 * (-2e-4 * t).exp()).collect();
    assert_eq!(s.classify(), State::StationaryStripes);
    // A pattern still changing is not stationary.
    let mut s = Synthetic::new();
    s.change_rate = Some(1e-3);
    assert_eq!(s.classify(), State::Other);

    // Diamonds need the global pair *and* both modes in the windows.
    let mut s = Synthetic::new();
    let p = plane();
    s.pattern = pattern(
        &structure_factor(p, &modes(p, &[(0.1, 3, 5), (0.09, 3, -5)])),
        &PatternThresholds::default(),
    );
    let local = |f: f64| LocalModes {
        windows: 16,
        window: (32, 32),
        two_mode_fraction: f,
        median_ratio: f,
    };
    s.local = Some(local(0.9));
    assert_eq!(s.classify(), State::StationaryDiamonds);
    s.local = Some(local(0.1));
    assert_eq!(s.classify(), State::StationaryStripes);
    // … and with a low uniformity and disclinations the same fields are a
    // mosaic.
    s.uniformity = vec![0.2; s.t.len()];
    s.defects = Defects {
        plus_half: 2,
        minus_half: 2,
    };
    let c = s.run();
    assert_eq!(c.state, State::DomainMosaic);
    assert!((c.uniformity_mean - 0.2).abs() < 1e-12);

    // A long oscillation about a fixed mean: period 97 500, 3 cycles.
    let mut s = Synthetic::new();
    s.psi =
        s.t.iter()
            .map(|&t| wrap_half_turn((45.0 * (2.0 * PI * t / 97_500.0).sin()).to_radians()))
            .collect();
    s.phi =
        s.t.iter()
            .map(|&t| wrap_half_turn((-90.0 + 30.0 * (2.0 * PI * (t - 4000.0) / 97_500.0).sin()).to_radians()))
            .collect();
    let c = s.run();
    assert_eq!(c.state, State::Oscillating);
    assert!((c.period.unwrap() - 97_500.0).abs() < 0.05 * 97_500.0, "{c:?}");
    assert!((c.lag.unwrap() - 4000.0).abs() < 500.0, "{c:?}");

    // A bulk rotation with the deformation following.
    let mut s = Synthetic::new();
    let rate = (-74f64).to_radians() / 1e4;
    s.psi =
        s.t.iter()
            .map(|&t| wrap_half_turn(rate * t + 0.2 * (t / 3000.0).sin()))
            .collect();
    s.phi =
        s.t.iter()
            .map(|&t| wrap_half_turn(0.7 + rate * (t - 800.0) + 0.2 * ((t - 800.0) / 3000.0).sin()))
            .collect();
    let c = s.run();
    assert_eq!(c.state, State::Rotating);
    let r = c.rotation.expect("a rotation");
    assert!((r.rate - rate).abs() < 0.02 * rate.abs(), "{r:?}");
    assert!((r.lag.expect("a lag") - 800.0).abs() <= 100.0, "{r:?}");

    // A director wave around the circumference.
    let mut s = Synthetic::new();
    let k = 2.0 * PI / 160.0;
    s.director_s = complex_lines(&s.t, 64, 160.0, |x, t| {
        Complex64::from_polar(1.0, 2.0 * 50f64.to_radians() * (k * (x - 3e-3 * t)).cos())
    });
    let c = s.run();
    assert_eq!(c.state, State::TravellingWave, "{c:?}");
    assert_eq!(c.wave.map(|w| w.line), Some(LineKind::DirectorAlongS));
    // A faint one-sided wave riding on a director that is otherwise uniform
    // travels cleanly, but holds 0.1 % of the line's power: not a wave.
    s.director_s = complex_lines(&s.t, 64, 160.0, |x, t| {
        Complex64::from_polar(1.0, 2e-4 * t) + 0.03 * Complex64::from_polar(1.0, k * (x - 3e-3 * t))
    });
    let c = s.run();
    assert_ne!(c.state, State::TravellingWave, "{c:?}");
    let w = c
        .waves
        .iter()
        .find(|w| w.line == LineKind::DirectorAlongS)
        .unwrap()
        .wave;
    assert!(w.dominant.travelled_wavelengths > 1.0 && w.strength < 0.01, "{w:?}");
    // The same modulation under a uniform rotation is not a wave.
    s.director_s = complex_lines(&s.t, 64, 160.0, |x, t| {
        Complex64::from_polar(1.0, 2e-4 * t) * (1.0 + 0.3 * (k * x).cos())
    });
    assert_ne!(s.classify(), State::TravellingWave);

    // A slow drift, less than a rotation: other.
    let mut s = Synthetic::new();
    s.psi =
        s.t.iter()
            .map(|&t| wrap_half_turn((45.0 - 1e-4 * t).to_radians()))
            .collect();
    let c = s.run();
    assert_eq!(c.state, State::Other);
    assert_eq!(c.other, Some(analysis::classify::OtherKind::Drifting));
}

#[test]
fn classification_codes_are_distinct_and_stable() {
    let codes: Vec<usize> = State::ALL.iter().map(|s| s.code()).collect();
    assert_eq!(codes, vec![0, 1, 2, 3, 4, 5, 6, 7, 8]);
    // Version 1's codes are unchanged.
    assert_eq!(State::TravellingWave.code(), 4);
    assert_eq!(State::StationaryDiamonds.code(), 2);
}

/// The director's long waves of a synthetic field, as a run records them
/// (`model::modes::director_modes` of every row): an independent path from
/// fields to the [`ModeSeries`] the classifier reads.
struct Modes {
    t: Vec<f64>,
    m: Vec<i64>,
    n: Vec<i64>,
    coefficients: Vec<(f64, f64)>,
    power: Vec<f64>,
    plane: Plane,
}

impl Modes {
    /// `2ψ(z, s, t)` sampled on the plane at the times `t`.
    fn of(p: Plane, t: &[f64], two_psi: impl Fn(f64, f64, f64) -> f64) -> Modes {
        let grid = model::Grid::new(p.nz, p.ns, p.lz, R);
        let mut coefficients = vec![];
        let mut power = vec![];
        for &time in t {
            let f = ordered_field(p, time, &two_psi);
            let row = model::modes::director_modes(&f);
            let (pairs, last) = row.split_at(row.len() - 1);
            coefficients.extend(pairs.chunks_exact(2).map(|c| (c[0], c[1])));
            power.push(last[0]);
            assert_eq!(f.grid, grid);
        }
        Modes {
            t: t.to_vec(),
            m: model::modes::mode_numbers(),
            n: model::modes::mode_numbers(),
            coefficients,
            power,
            plane: p,
        }
    }

    fn series(&self) -> ModeSeries<'_> {
        ModeSeries {
            t: &self.t,
            m: &self.m,
            n: &self.n,
            coefficients: &self.coefficients,
            power: &self.power,
            lz: self.plane.lz,
            radius: R,
        }
    }
}

/// An ordered director `|Q| = 1/√2` at the angle `ψ = ½·two_psi(z, s, t)`.
fn ordered_field(p: Plane, t: f64, two_psi: &impl Fn(f64, f64, f64) -> f64) -> model::Fields {
    let mut f = model::Fields::zeros(model::Grid::new(p.nz, p.ns, p.lz, R));
    for i in 0..p.nz {
        for j in 0..p.ns {
            let (z, s) = (i as f64 * p.lz / p.nz as f64, j as f64 * p.ls / p.ns as f64);
            let a = two_psi(z, s, t);
            f.q1[i * p.ns + j] = a.cos() / 2f64.sqrt();
            f.q2[i * p.ns + j] = a.sin() / 2f64.sqrt();
        }
    }
    f
}

fn wave_plane() -> Plane {
    Plane {
        nz: 48,
        ns: 64,
        lz: 600.0,
        ls: 2.0 * PI * R,
    }
}

/// Rows every 400 over 50 000: a wave of speed 0.05 and wavelength 600
/// moves 4 wavelengths, 0.21 rad a row.
fn wave_times() -> Vec<f64> {
    (0..=125).map(|k| 400.0 * k as f64).collect()
}

#[test]
fn a_wave_is_read_in_two_dimensions_with_its_direction_and_speed() {
    let p = wave_plane();
    let t = wave_times();
    let amp = 2.0 * 40f64.to_radians();
    let (kz1, ks1) = (2.0 * PI / p.lz, 1.0 / R);
    // Director at 90° (2ψ = π) modulated by a travelling pattern.
    let cases: [(&str, i64, i64, f64, Direction); 4] = [
        ("axial", 1, 0, 0.05, Direction::Axial),
        ("axial, towards −z", 1, 0, -0.04, Direction::Axial),
        ("around the circumference", 0, 2, 0.03, Direction::Circumferential),
        ("helical", 1, 1, 0.05, Direction::Helical),
    ];
    for (what, m, n, c, direction) in cases {
        let (kz, ks) = (m as f64 * kz1, n as f64 * ks1);
        let k = kz.hypot(ks);
        let modes = Modes::of(p, &t, |z, s, t| PI + amp * (kz * z + ks * s - c * k * t).cos());
        let w = plane_wave(&modes.series()).expect("a pair");
        assert_eq!(w.direction, direction, "{what}: {w:?}");
        assert_eq!((w.dominant.m.abs(), w.dominant.n.abs()), (m, n), "{what}: {w:?}");
        assert!(w.travelling, "{what}: {w:?}");
        assert!(
            (w.speed() - c).abs() < 1e-3 * c.abs(),
            "{what}: speed {} against {c}",
            w.speed()
        );
        // Both members of the pair move at the same velocity along k̂.
        assert!((w.partner.speed - c).abs() < 1e-3 * c.abs(), "{what}: {w:?}");
        let angle = ks.atan2(kz);
        assert!((w.wavevector_angle - angle).abs() < 1e-12, "{what}: {w:?}");
        assert!((w.wavelength - 2.0 * PI / k).abs() < 1e-9, "{what}");
        assert!(w.coherence > 0.5, "{what}: {w:?}");
    }
    // The helical wave's angle: atan((1/R)/(2π/600)) = 43.7°.
    assert!((ks1.atan2(kz1).to_degrees() - 43.68).abs() < 0.01);
}

#[test]
fn a_modulation_under_a_bulk_turn_is_a_standing_pattern_not_a_wave() {
    let p = wave_plane();
    let t = wave_times();
    let kz = 2.0 * PI / p.lz;
    // The whole director turns at Ω (2ψ gains 2Ω t) under a fixed axial
    // modulation: the ±k components share the phase e^{2iΩt}.
    let omega = 80f64.to_radians() / 1e4;
    let modes = Modes::of(p, &t, |z, _, t| 2.0 * omega * t + 0.8 * (kz * z).cos());
    let w = plane_wave(&modes.series()).expect("a pair");
    assert_eq!((w.dominant.m.abs(), w.dominant.n), (1, 0), "{w:?}");
    assert!(!w.travelling, "{w:?}");
    assert!(w.dominant.speed * w.partner.speed < 0.0, "{w:?}");
    // … and the classifier, given the same director as lines and modes,
    // does not call it a wave.
    let mut s = Synthetic::new();
    let tt = s.t.clone();
    s.modes = Some(Modes::of(
        p,
        &tt[tt.len() / 2..].iter().step_by(10).copied().collect::<Vec<_>>(),
        |z, _, t| 2.0 * omega * t + 0.8 * (kz * z).cos(),
    ));
    assert_ne!(s.classify(), State::TravellingWave);
}

#[test]
fn the_classifier_names_a_wave_by_its_wavevector_not_by_its_line() {
    let p = wave_plane();
    let (kz, ks) = (2.0 * PI / p.lz, 1.0 / R);
    let k = kz.hypot(ks);
    let mut s = Synthetic::new();
    // Rows of the analysed window (the last half of 0..300 000), every 2000.
    let rows: Vec<f64> = s.t.iter().copied().filter(|t| *t >= 150_000.0).step_by(10).collect();
    s.modes = Some(Modes::of(p, &rows, |z, s, t| {
        PI + 1.4 * (kz * z + ks * s - 0.01 * k * t).cos()
    }));
    let c = s.run();
    assert_eq!(c.state, State::TravellingWave, "{}", c.reason);
    let w = c.plane_wave.expect("a 2-D reading");
    assert_eq!(w.direction, Direction::Helical);
    assert!(c.reason.contains("helical at +44° to the axis"), "{}", c.reason);
    // The still lines of Synthetic::new() would have said nothing: the 2-D
    // reading decides.
    assert!(c.waves.iter().all(|l| !l.wave.travelling || l.wave.strength < 0.1));
}

#[test]
fn a_director_wound_round_the_cylinder_without_defects_is_a_winding_not_a_mosaic() {
    let p = wave_plane();
    // 2ψ winds once around the circumference (mode (0, 1)), a little
    // modulated along z: its mean vanishes (A ≈ 0) but there is no defect.
    let two_psi = |z: f64, s: f64| s / R + 0.3 * (2.0 * PI * z / p.lz).sin();
    let f = ordered_field(p, 0.0, &|z, s, _| two_psi(z, s));
    let (q1, q2) = (&f.q1, &f.q2);
    let d = defects(p.nz, p.ns, q1, q2);
    assert_eq!(d.total(), 0);
    let wind = winding(p.nz, p.ns, q1, q2);
    assert_eq!((wind.m, wind.n), (0, 1), "{wind:?}");
    assert_eq!((wind.agreement_m, wind.agreement_n), (1.0, 1.0));
    assert!(uniformity(q1, q2) < 0.05);

    let mut s = Synthetic::new();
    s.uniformity = vec![uniformity(q1, q2); s.t.len()];
    s.defects = d;
    s.winding = wind;
    let c = s.run();
    assert_eq!(c.state, State::Winding, "{}", c.reason);
    // The same low uniformity with disclinations is a mosaic …
    s.defects = Defects {
        plus_half: 3,
        minus_half: 3,
    };
    assert_eq!(s.classify(), State::DomainMosaic);
    // … and without either, neither: when it has not settled, the reason
    // names it a smooth director modulation.
    s.defects = Defects::default();
    s.winding = Winding::default();
    let c = s.run();
    assert!(!matches!(c.state, State::DomainMosaic | State::Winding), "{}", c.reason);
    // With the mean angles still wandering (not settled), the reason
    // names the texture a smooth director modulation.
    // A mean-reverting random walk (a fixed LCG): no period, no trend.
    let walk = |seed: u64| -> Vec<f64> {
        let (mut x, mut r) = (0.0f64, seed);
        (0..s.t.len())
            .map(|_| {
                r = r.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                x = 0.97 * x + 0.08 * ((r >> 11) as f64 / (1u64 << 53) as f64 - 0.5);
                x
            })
            .collect()
    };
    s.psi = walk(1);
    s.phi = walk(2);
    s.change_rate = Some(5e-5);
    let c = s.run();
    assert_eq!(c.state, State::Other, "{}", c.reason);
    assert!(c.reason.contains("smooth director modulation"), "{}", c.reason);
}
