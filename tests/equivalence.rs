//! On a reduced problem where `fd2-euler` is affordable,
//! adaptive `fd2-rkc2` reaches the same states as the paper's scheme at the
//! three named points of Fig. 2 (`ζ = −0.04`; `λ = 0.01, −0.01, −0.05`):
//! same classifier label, same dominant mode, and the same orientations,
//! amplitude and growth rate to stated tolerances.
//!
//! The reduced problem is the quick profile's cylinder (64 × 256 points,
//! `lz = 64`, `R = 100`) to `t = 6000`, director at 45°, noise 1e-3 on `w`;
//! `fd2-euler` runs at `dt = 0.2`, its largest step stable over the run
//! (docs/findings.md, "Scheme equivalence"), `fd2-rkc2` at the tolerance the `paper` profile uses, with
//! no `dt_max`: the growth bound (`σh ≤ 0.05`, solver `growth_bound`) is
//! what keeps its growth phase accurate. Without any bound on the step
//! (steps no longer end at series rows) this test fails:
//! ψ at λ = 0.01 differs by 0.013° at t = 6000, the labels still agree
//! (measured).

use serde_json::Value;
use workspace_tests::scratch;

const MANIFEST: &str = r#"
[experiment]
id = "equivalence"

[model]
zeta = -0.04
pressure = 0.0

[grid]
nz = 64
ns = 256
lz = 64.0

[time]
scheme = "fd2-euler"
dt = 0.2
t_end = 6000.0
save_every = 1500.0
series_every = 50.0

[initial]
director_deg = 45.0
noise = { fields = ["w"], amplitude = 1e-3, seed = 1 }

[sweep]
mode = "zip"
labels = ["lambda=+0.01", "lambda=-0.01", "lambda=-0.05"]
lambda = [0.01, -0.01, -0.05]

[profiles.fast]
time = { scheme = "fd2-rkc2", dt = 0.1, tolerance = 1e-5 }
"#;

fn analyses(out: &str) -> Vec<Value> {
    let v: Value = serde_json::from_str(out).expect("JSON");
    assert_eq!(v["schema_version"], 2);
    v["runs"]
        .as_array()
        .expect("array")
        .iter()
        .map(|r| r["analysis"].clone())
        .collect()
}

fn num(v: &Value, path: &[&str]) -> f64 {
    let mut x = v;
    for p in path {
        x = &x[*p];
    }
    x.as_f64().unwrap_or_else(|| panic!("{path:?} missing in {v}"))
}

#[test]
fn fast_scheme_reaches_the_paper_schemes_states_at_the_named_points() {
    let s = scratch![];
    let m = s.manifest("equivalence.toml");
    std::fs::write(&m, MANIFEST).unwrap();
    let euler = analyses(&s.cli(&["run", m.to_str().unwrap(), "--json", "--analyse"]).ok().stdout);
    let fast = analyses(
        &s.cli(&["run", m.to_str().unwrap(), "--json", "--analyse", "--profile", "fast"])
            .ok()
            .stdout,
    );
    assert_eq!(euler.len(), 3);
    for (e, f) in euler.iter().zip(&fast) {
        let ctx = format!("\nfd2-euler: {e}\nfd2-rkc2: {f}");
        assert_same_state_and_mode(e, f, &ctx);
        // Tolerances are about twice the measured agreement, which is
        // fd2-euler's own O(dt) error at dt = 0.2: the final orientations
        // differ by ≤ 0.0027°, rms w by ≤ 3.0e-4 relative. Checked to fail
        // when fd2-rkc2 is broken mildly: with its first-stage coefficient
        // μ̃₁ off by 2 % the differences become 0.0106° and 1.3e-3.
        assert_orientations_within(e, f, &[("psi_final_deg", 0.006), ("phi_final_deg", 0.006)], &ctx);
        let (we, wf) = (num(e, &["w_rms_final"]), num(f, &["w_rms_final"]));
        assert!((we - wf).abs() <= 6e-4 * we, "rms w {we} vs {wf}{ctx}");
        // Growth rate of the linear phase, to within the fits' own errors.
        let g = |v: &Value| {
            (
                num(v, &["classification", "growth", "rate"]),
                num(v, &["classification", "growth", "stderr"]),
            )
        };
        let ((re, se), (rf, sf)) = (g(e), g(f));
        assert!(
            (re - rf).abs() <= 0.02 * re.abs() + 3.0 * (se + sf),
            "growth {re} ± {se} vs {rf} ± {sf}{ctx}"
        );
        // Period and wave speed: present in both or in neither.
        for k in ["period", "wave"] {
            assert_eq!(
                e["classification"][k].is_null(),
                f["classification"][k].is_null(),
                "{k}{ctx}"
            );
        }
    }
}

/// Runs `manifest` (a study under `experiments/studies/`) under `profile`
/// in the scratch cache and returns each point's analysis.
fn study(s: &workspace_tests::Scratch, manifest: &str, profile: &str) -> Vec<Value> {
    study_with(s, manifest, profile, &[])
}

/// [`study`] with further arguments (`--set …`).
fn study_with(s: &workspace_tests::Scratch, manifest: &str, profile: &str, extra: &[&str]) -> Vec<Value> {
    let path = workspace_tests::repo().join("experiments/studies").join(manifest);
    let mut args = vec![
        "run",
        path.to_str().unwrap(),
        "--json",
        "--analyse",
        "--profile",
        profile,
    ];
    args.extend_from_slice(extra);
    analyses(&s.cli(&args).ok().stdout)
}

/// The same label, pattern kind and dominant mode (m, n) of the final
/// structure factor.
fn assert_same_state_and_mode(e: &Value, f: &Value, ctx: &str) {
    assert_eq!(e["classification"]["state"], f["classification"]["state"], "{ctx}");
    for k in ["m", "n"] {
        assert_eq!(e["pattern"]["primary"][k], f["pattern"]["primary"][k], "{ctx}");
    }
    assert_eq!(e["pattern"]["kind"], f["pattern"]["kind"], "{ctx}");
}

/// Both stationary diamonds, with the same two mirror modes.
fn assert_same_diamonds(e: &Value, f: &Value, ctx: &str) {
    for v in [e, f] {
        assert_eq!(v["classification"]["state"], "stationary_diamonds", "{ctx}");
    }
    for peak in ["primary", "partner"] {
        for k in ["m", "n"] {
            assert_eq!(e["pattern"][peak][k], f["pattern"][peak][k], "{peak}.{k}{ctx}");
        }
    }
}

/// Each `(key, bound)`: the final orientation `key` (degrees) differs by at most `bound` degrees.
fn assert_orientations_within(e: &Value, f: &Value, bounds: &[(&str, f64)], ctx: &str) {
    for &(k, bound) in bounds {
        let d = (num(e, &[k]) - num(f, &[k])).abs();
        assert!(d <= bound, "{k} differs by {d}°{ctx}");
    }
}

/// On the diamond state. A lattice seeded at its
/// saturated amplitude (experiments/studies/equivalence-diamonds.toml:
/// (3, ±6) on the quick domain, director 90°, the Fig. 2a point) evolved
/// 10 000 time units by `fd2-euler` at `dt = 0.2` and by adaptive `fd2-rkc2`:
/// both stationary diamonds with the same mirror modes, and the amplitude,
/// orientations and two-mode fraction agree to about twice the measured
/// differences: rms w 1.6e-6 relative, ψ̄ 2.7e-10 rad, φ̄ 1.6e-10 rad, peak
/// weight 7.6e-6. These grew with `ADAPTIVE_NUMERICS_VERSION` 5 (they were
/// 1.0e-6, 9e-11, 2e-10 and 6e-7 with `dt_max = 50`): on a saturated
/// pattern the growth bound no longer caps the step, so the tolerance of
/// 1e-5 alone sets it (steps of ~250) and the difference is RKC's error at
/// that tolerance, not a disagreement: at `tolerance = 1e-6` it shrinks to
/// 7e-8 (rms w), 8e-11 rad (ψ̄) and 1.9e-6 (weight), measured.
#[test]
fn fast_scheme_reaches_the_paper_schemes_diamonds() {
    let s = scratch![];
    let (e, f) = (
        study(&s, "equivalence-diamonds.toml", "euler"),
        study(&s, "equivalence-diamonds.toml", "quick"),
    );
    let (e, f) = (&e[0], &f[0]);
    let ctx = format!("\nfd2-euler: {e}\nfd2-rkc2: {f}");
    assert_same_diamonds(e, f, &ctx);
    let (we, wf) = (num(e, &["w_rms_final"]), num(f, &["w_rms_final"]));
    assert!((we - wf).abs() <= 3.5e-6 * we, "rms w {we} vs {wf}{ctx}");
    // Bounds in radians, as measured; the JSON is in degrees.
    let bounds = [
        ("psi_final_deg", 6e-10_f64.to_degrees()),
        ("phi_final_deg", 5e-10_f64.to_degrees()),
    ];
    assert_orientations_within(e, f, &bounds, &ctx);
    let weight = |v: &Value| num(v, &["pattern", "primary", "weight"]);
    assert!((weight(e) - weight(f)).abs() <= 1.5e-5, "peak weight{ctx}");
    let two = |v: &Value| num(v, &["classification", "local", "two_mode_fraction"]);
    assert!((two(e) - two(f)).abs() <= 1e-6, "two-mode fraction{ctx}");
}

/// From disordered starts, in distribution over seeds.
/// The same disordered state can end on different branches under the two
/// schemes (docs/findings.md, "Scheme equivalence"), so they are compared as ensembles: four seeds of
/// experiments/studies/equivalence-disordered.toml (λ = −0.05, where
/// mosaics, rotation and drift all occur) under each scheme. Over the
/// study's twelve seeds the counts per state differ by at most one and the
/// mean uniformity by 0.05 (0.62 against 0.67); on these four the labels
/// coincide and the mean uniformity differs by 0.005. The bounds — counts
/// within one seed, mean uniformity within 0.1 — are those of twelve seeds:
/// a distribution, not a trajectory, is what is claimed.
#[test]
fn fast_scheme_reaches_the_paper_schemes_states_from_disordered_starts_in_distribution() {
    let s = scratch![];
    let (e, f) = (
        study(&s, "equivalence-disordered.toml", "ci-euler"),
        study(&s, "equivalence-disordered.toml", "ci"),
    );
    assert_eq!((e.len(), f.len()), (4, 4));
    let count =
        |runs: &[Value], state: &str| runs.iter().filter(|a| a["classification"]["state"] == state).count() as i64;
    let states: std::collections::BTreeSet<String> = e
        .iter()
        .chain(&f)
        .map(|a| a["classification"]["state"].as_str().unwrap().to_string())
        .collect();
    let ctx = |e: &[Value], f: &[Value]| {
        let labels = |v: &[Value]| {
            v.iter()
                .map(|a| a["classification"]["state"].to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        format!("\nfd2-euler: {}\nfd2-rkc2: {}", labels(e), labels(f))
    };
    for st in &states {
        assert!(
            (count(&e, st) - count(&f, st)).abs() <= 1,
            "{st}: {} against {}{}",
            count(&e, st),
            count(&f, st),
            ctx(&e, &f)
        );
    }
    assert!(
        states.len() >= 2,
        "the ensemble shows more than one state{}",
        ctx(&e, &f)
    );
    let mean_a = |v: &[Value]| {
        v.iter()
            .map(|a| num(a, &["classification", "uniformity_mean"]))
            .sum::<f64>()
            / 4.0
    };
    let (ae, af) = (mean_a(&e), mean_a(&f));
    assert!(
        (ae - af).abs() <= 0.1,
        "mean uniformity {ae} against {af}{}",
        ctx(&e, &f)
    );
}

/// The single-precision scheme against the f64 one it rounds, on the same
/// three reduced problems (docs/solver.md, "Single precision"). Each pair
/// runs the same manifest and profile, `fd2-rkc2-f32` set by `--set`, so the
/// two differ in the state's precision only.
mod single_precision {
    use super::*;

    const F32: &str = "time.scheme=fd2-rkc2-f32";

    fn study_f32(s: &workspace_tests::Scratch, manifest: &str, profile: &str) -> Vec<Value> {
        study_with(s, manifest, profile, &["--set", F32])
    }

    /// The three named points: the same labels and modes, and the
    /// orientations, amplitude and growth rate. Measured (2026-12-22): final
    /// orientations within 1.6e-3° (λ = −0.05; 2.7e-4° at the others), rms
    /// w within 1.7e-4 relative, growth rates within 8e-5 relative; the
    /// bounds on orientations and rms w are those fd2-rkc2 is held to
    /// against fd2-euler (4× and 3.5× the measured), on growth 12×.
    #[test]
    fn f32_reaches_the_f64_states_at_the_named_points() {
        let s = scratch![];
        let m = s.manifest("equivalence.toml");
        std::fs::write(&m, MANIFEST).unwrap();
        let run = |extra: &[&str]| {
            let mut args = vec!["run", m.to_str().unwrap(), "--json", "--analyse", "--profile", "fast"];
            args.extend_from_slice(extra);
            analyses(&s.cli(&args).ok().stdout)
        };
        let (wide, narrow) = (run(&[]), run(&["--set", F32]));
        assert_eq!(narrow.len(), 3);
        for (e, f) in wide.iter().zip(&narrow) {
            let ctx = format!("\nfd2-rkc2: {e}\nfd2-rkc2-f32: {f}");
            assert_same_state_and_mode(e, f, &ctx);
            assert_orientations_within(e, f, &[("psi_final_deg", 0.006), ("phi_final_deg", 0.006)], &ctx);
            let (we, wf) = (num(e, &["w_rms_final"]), num(f, &["w_rms_final"]));
            assert!((we - wf).abs() <= 6e-4 * we, "rms w {we} vs {wf}{ctx}");
            let (re, rf) = (
                num(e, &["classification", "growth", "rate"]),
                num(f, &["classification", "growth", "rate"]),
            );
            assert!((re - rf).abs() <= 1e-3 * re.abs(), "growth {re} vs {rf}{ctx}");
        }
    }

    /// The diamond lattice seeded at its saturated amplitude: stationary
    /// diamonds with the same mirror modes in both precisions. Measured: rms
    /// w within 2.2e-6 relative, ψ̄ within 4.5e-6°, φ̄ within 3.9e-6°.
    /// Bounds 1e-5, 2.5e-5° and 2e-5°. The φ̄ bound was 1e-6° (10× the
    /// 1e-7° of the f32 kernel before its reference state): φ̄ of a mirror
    /// pair is zero by symmetry, and what both precisions show (1.5e-4°) is
    /// the asymmetry their roundings leave, which moved when the kernel's
    /// roundings did (`model::rhs::reference`). It is now held to the same
    /// scale as ψ̄; a wrong mode or a lattice turned by 1e-3° still fails.
    #[test]
    fn f32_keeps_the_f64_diamonds() {
        let s = scratch![];
        let (e, f) = (
            study(&s, "equivalence-diamonds.toml", "quick"),
            study_f32(&s, "equivalence-diamonds.toml", "quick"),
        );
        let (e, f) = (&e[0], &f[0]);
        let ctx = format!("\nfd2-rkc2: {e}\nfd2-rkc2-f32: {f}");
        assert_same_diamonds(e, f, &ctx);
        let (we, wf) = (num(e, &["w_rms_final"]), num(f, &["w_rms_final"]));
        assert!((we - wf).abs() <= 1e-5 * we, "rms w {we} vs {wf}{ctx}");
        assert_orientations_within(e, f, &[("psi_final_deg", 2.5e-5), ("phi_final_deg", 2e-5)], &ctx);
    }

    /// Disordered starts: four seeds in each precision. The f64 schemes
    /// are compared as a distribution (their branches may differ); f32
    /// against f64 does better, so more is asked: the same label seed by
    /// seed, and the mean uniformity within 2e-5 (measured: the same four
    /// labels, 1.6e-6).
    #[test]
    fn f32_reaches_the_f64_states_from_disordered_starts() {
        let s = scratch![];
        let (e, f) = (
            study(&s, "equivalence-disordered.toml", "ci"),
            study_f32(&s, "equivalence-disordered.toml", "ci"),
        );
        assert_eq!((e.len(), f.len()), (4, 4));
        let label = |v: &[Value]| {
            v.iter()
                .map(|a| a["classification"]["state"].as_str().unwrap().to_string())
                .collect::<Vec<_>>()
        };
        assert_eq!(label(&e), label(&f), "labels seed by seed");
        let mean_a = |v: &[Value]| {
            v.iter()
                .map(|a| num(a, &["classification", "uniformity_mean"]))
                .sum::<f64>()
                / 4.0
        };
        let (ae, af) = (mean_a(&e), mean_a(&f));
        assert!((ae - af).abs() <= 2e-5, "mean uniformity {ae} against {af}");
    }
}
