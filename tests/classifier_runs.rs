//! The state classifier on stored runs of each kind:
//! compact copies of real runs (`tests/fixtures/states/*.h5`, made with
//! `cargo xtask fixture`; their sources in `tests/fixtures/states/README.md`)
//! go through the same analysis as the pipeline's, and the state and its
//! numbers are checked against an independent reading of the full runs
//! (numpy, from the saved fields and lines; values in the README there).
//! The series of a fixture are thinned to ~100 rows, so the tolerances allow
//! for the coarser sampling, and say so.

use ::pipeline::analyse::{analyse, RunAnalysis};
use analysis::classify::{LineKind, State};
use store::ResultReader;

fn fixture(name: &str) -> RunAnalysis {
    let path = workspace_tests::repo().join(format!("tests/fixtures/states/{name}.h5"));
    let res = ResultReader::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    analyse(&res).unwrap_or_else(|e| panic!("{name}: {e:#}"))
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!((got - want).abs() <= tol, "{what}: {got} against {want} ± {tol}");
}

#[test]
fn a_perturbation_that_dies_away_is_stable() {
    // fig1d-markers (quick), ζ = 0.003, ψ = 0°: below onset.
    let a = fixture("stable");
    assert_eq!(a.classification.state, State::Stable, "{}", a.classification.reason);
    assert!(a.classification.growth.is_some_and(|g| g.rate < 0.0));
}

#[test]
fn the_circumferential_director_at_lambda_plus_0_01_forms_stationary_diamonds() {
    // Fig. 2a quick to T = 150 000: numpy finds the pair (m, n) = (3, ∓6),
    // wavelength 46.1 at φ = ∓26.1°, both modes in every window, A = 1.
    let a = fixture("diamonds");
    let c = &a.classification;
    assert_eq!(c.state, State::StationaryDiamonds, "{}", c.reason);
    let (p, q) = (a.pattern.primary.unwrap(), a.pattern.partner.unwrap());
    for k in [p, q] {
        close("wavelength", k.wavelength, 46.1, 0.1);
        close("|φ|", k.phi.abs().to_degrees(), 26.1, 0.1);
    }
    assert!(p.phi * q.phi < 0.0, "a mirror pair: {p:?} {q:?}");
    assert!(c.local.unwrap().two_mode_fraction > 0.9);
    close("A", c.uniformity_final, 1.0, 1e-3);
    assert_eq!(c.defects.total(), 0);
}

#[test]
fn a_lattice_dominated_by_one_family_is_stripes() {
    // Fig. 2c quick, λ = 0.01, ζ = −0.02, seed 2: cells, but the mirror
    // family (numpy: 0.052 + 0.026 at −36°, −41°) carries less than 0.3 of
    // the primary family's power (0.105 + 0.089 + 0.058 + 0.066 around
    // +44°): stripes by the rule, a borderline case (seed 1 is diamonds).
    let a = fixture("stripes");
    let c = &a.classification;
    assert_eq!(c.state, State::StationaryStripes, "{}", c.reason);
    let p = a.pattern.primary.unwrap();
    close("φ", p.phi.to_degrees(), 44.4, 0.1);
    assert!(a.pattern.partner.is_none());
}

#[test]
fn the_circumferential_director_at_lambda_minus_0_01_oscillates_about_a_fixed_mean() {
    // Fig. 2b quick to T = 300 000: numpy's crossings of the mean (same
    // hysteresis) give a period of 97 705 from six crossings. The fixture
    // samples every 3 100 time units, so the crossing times move by up to
    // one sample.
    let a = fixture("oscillating");
    let c = &a.classification;
    assert_eq!(c.state, State::Oscillating, "{}", c.reason);
    close("period", c.period.unwrap(), 97_705.0, 3_100.0);
    let o = c.oscillation.unwrap();
    assert!(o.mean.to_degrees().abs() < 10.0, "about a fixed mean near 0°: {o:?}");
    assert!(
        o.amplitude.to_degrees() > 40.0 && o.amplitude.to_degrees() < 55.0,
        "{o:?}"
    );
    assert!(c.lag.unwrap().abs() < 0.25 * c.period.unwrap());
}

#[test]
fn the_circumferential_director_at_lambda_minus_0_05_rotates() {
    // Fig. 2d quick to T = 150 000: numpy's straight lines through the
    // unwrapped angles over the last half: ψ̄ +74.0°, φ̄ +64.6° per 10⁴.
    let a = fixture("rotating");
    let c = &a.classification;
    assert_eq!(c.state, State::Rotating, "{}", c.reason);
    let r = c.rotation.unwrap();
    close("ψ̄ rate", r.rate.to_degrees() * 1e4, 74.0, 1.0);
    close("φ̄ rate", r.phi_rate.to_degrees() * 1e4, 64.6, 1.0);
    close("half-turn", r.half_turn_period, 180.0 / 74.0 * 1e4, 400.0);
    // The director's modulation around the circumference (10 % of the
    // line's power) turns with it: its ±m components move oppositely, a
    // standing pattern, not a wave.
    let s = c
        .waves
        .iter()
        .find(|w| w.line == LineKind::DirectorAlongS)
        .unwrap()
        .wave;
    assert!(s.strength > 0.05 && !s.travelling, "{s:?}");
}

#[test]
fn a_disordered_start_that_orders_and_turns_is_a_rotation_not_a_wave() {
    // Disordered start, λ = −0.05, seed 2, T = 75 000: the director orders
    // (numpy: A = 0.995) and turns at +79.3° per 10⁴. Along z, exp(2iψ)
    // carries a faint modulation (its mode +1 moves 3.9 axial lengths in the
    // last half of the full run) that holds almost none of the line's power.
    let a = fixture("rotating-disordered");
    let c = &a.classification;
    assert_eq!(c.state, State::Rotating, "{}", c.reason);
    close("ψ̄ rate", c.rotation.unwrap().rate.to_degrees() * 1e4, 79.3, 1.0);
    let z = c
        .waves
        .iter()
        .find(|w| w.line == LineKind::DirectorAlongZ)
        .unwrap()
        .wave;
    assert!(z.strength < 0.01, "{z:?}");
}

#[test]
fn a_disordered_start_at_lambda_plus_0_01_is_a_mosaic_of_domains() {
    // Disordered start, seed 1, T = 75 000: numpy finds A = 0.309 and 11 + 11
    // half-disclinations in the final frame.
    let a = fixture("mosaic");
    let c = &a.classification;
    assert_eq!(c.state, State::DomainMosaic, "{}", c.reason);
    close("A", c.uniformity_final, 0.309, 2e-3);
    assert_eq!((c.defects.plus_half, c.defects.minus_half), (11, 11));
}

#[test]
fn a_disordered_start_at_lambda_minus_0_05_can_carry_a_wave_around_the_circumference() {
    // Disordered start, seed 3, T = 75 000: numpy's phase line of mode +1 of
    // exp(2iψ) along s over the last half: c = −2.77e-2, 1.65 circumferences,
    // 86 % of the pair; mode −1 moves the same way (−3.7e-2).
    let a = fixture("travelling-wave");
    let c = &a.classification;
    assert_eq!(c.state, State::TravellingWave, "{}", c.reason);
    let w = c.wave.unwrap();
    assert_eq!(w.line, LineKind::DirectorAlongS);
    assert_eq!(w.wave.dominant.mode.abs(), 1);
    close("speed", w.wave.speed(), -2.77e-2, 1.5e-3);
    assert!(w.wave.travelling);
    // Its deformation has a global ±φ pair, but not in the same place: the
    // local windows hold one mode or the other.
    assert!(a.pattern.partner.is_some());
    assert!(c.local.unwrap().two_mode_fraction < 0.1, "{:?}", c.local);
}

#[test]
fn rings_at_the_papers_end_time_are_still_evolving() {
    // study-rings: at T = 25 000 the axisymmetric rings (wavelength 22–26,
    // φ = 0) still grow: the pattern is not steady, so the run is "other".
    let a = fixture("evolving");
    let c = &a.classification;
    assert_eq!(c.state, State::Other, "{}", c.reason);
    assert_eq!(c.other, Some(analysis::classify::OtherKind::Evolving));
    assert!(a.pattern.primary.unwrap().phi.abs() < 1e-9);
}

#[test]
fn the_paper_length_carries_a_director_wave_along_the_axis() {
    // fig2d-kymograph, point "axial wave" (ζ = −0.08, λ = −0.05, seed 1),
    // 154² on Lz = 614, T = 100 000. numpy's 2-D FFT of exp(2iψ) of the
    // saved frames (every 1 000) over the last half: the strongest pair is
    // (m, n) = (±2, 0), wavelength 307, mode (2, 0) moving at +0.0496 and
    // its mirror (−2, 0) at +0.0462 along +z (both the same way: travelling),
    // 43 % of the non-uniform power. The line along z alone cannot tell this
    // from a wave around the shell crossing it; the 2-D reading can.
    let a = fixture("axial-wave");
    let c = &a.classification;
    assert_eq!(c.state, State::TravellingWave, "{}", c.reason);
    let p = c.plane_wave.expect("the fixture holds /modes");
    assert_eq!(
        p.direction,
        analysis::director_waves::Direction::Axial,
        "{}",
        p.describe()
    );
    assert_eq!((p.dominant.m.abs(), p.dominant.n), (2, 0));
    close("wavelength", p.wavelength, 307.0, 1.0);
    // The fixture's modes are thinned to every 20th row (every 1 000 time
    // units, 6 samples a period): the phase line's slope is kept to ~5 %.
    close("speed", p.speed(), 0.049, 0.004);
    assert!(p.travelling && p.dominant.travelled_wavelengths > 3.0);
    close("coherence", p.coherence, 0.43, 0.05);
    assert_eq!(analysis::states::Category::of(c), analysis::states::Category::AxialWave);
}
