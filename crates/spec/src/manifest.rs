//! The manifest schema, exactly as written in TOML. Every section rejects
//! unknown keys; every physics key is optional here and takes its docs/model.md §4
//! default when a run spec is resolved, so a missing key and a default are
//! distinguishable (which the conflict checks need).
//!
//! docs/manifest.md documents every key; a test keeps the
//! two in sync.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub experiment: ExperimentSection,
    #[serde(default)]
    pub model: ModelSection,
    #[serde(default)]
    pub grid: GridSection,
    #[serde(default)]
    pub time: TimeSection,
    #[serde(default)]
    pub initial: InitialSection,
    pub linear: Option<LinearSection>,
    /// Parsed by [`crate::sweep`], which names bad keys itself.
    pub sweep: Option<toml::Table>,
    #[serde(default)]
    pub profiles: BTreeMap<String, Profile>,
    pub figure: Option<FigureSection>,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSection {
    /// File-name-safe identifier: figures go to `figures/<id>.png`.
    pub id: String,
    pub title: Option<String>,
    pub description: Option<String>,
    /// The paper's panel this reproduces ("1d"), for listings.
    pub figure: Option<String>,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct ModelSection {
    pub E: Option<f64>,
    pub nu: Option<f64>,
    pub h: Option<f64>,
    pub R: Option<f64>,
    pub L: Option<f64>,
    pub A: Option<f64>,
    pub eta: Option<f64>,
    pub gamma: Option<f64>,
    pub Gamma: Option<f64>,
    pub zeta: Option<f64>,
    pub lambda: Option<f64>,
    pub pressure: Option<PressureValue>,
}

/// `pressure = 0.0` or `pressure = "balanced"`.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum PressureValue {
    Number(f64),
    Word(String),
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GridSection {
    /// Signed so that `-4` gets our message, not a deserializer's.
    pub nz: Option<i64>,
    pub ns: Option<i64>,
    pub lz: Option<f64>,
}

/// The grid defaults, in one place: the paper's 614 × 614 points on
/// `Lz = 614`.
impl GridSection {
    pub fn nz(&self) -> i64 {
        self.nz.unwrap_or(614)
    }
    pub fn ns(&self) -> i64 {
        self.ns.unwrap_or(614)
    }
    pub fn lz(&self) -> f64 {
        self.lz.unwrap_or(614.0)
    }
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeSection {
    pub scheme: Option<String>,
    pub dt: Option<f64>,
    pub t_end: Option<f64>,
    pub save_every: Option<f64>,
    /// Series sampling interval; default `save_every/10`.
    pub series_every: Option<f64>,
    /// Extra checkpoints (one follows every frame anyway); not hashed.
    pub checkpoint_every: Option<f64>,
    /// Adaptive stepping: local error tolerance; `dt` is then the first step.
    pub tolerance: Option<f64>,
    /// Largest adaptive step.
    pub dt_max: Option<f64>,
}

/// The time defaults, in one place: the paper's scheme, 500 000 Euler
/// steps of 0.05 to T = 25 000, a frame every 50.
impl TimeSection {
    pub fn scheme(&self) -> &str {
        self.scheme.as_deref().unwrap_or("fd2-euler")
    }
    pub fn dt(&self) -> f64 {
        self.dt.unwrap_or(0.05)
    }
    pub fn t_end(&self) -> f64 {
        self.t_end.unwrap_or(25_000.0)
    }
    pub fn save_every(&self) -> f64 {
        self.save_every.unwrap_or(50.0)
    }
    /// Ten series samples per frame, at least one per step.
    pub fn series_every(&self) -> f64 {
        let (dt, save) = (self.dt(), self.save_every());
        self.series_every
            .unwrap_or_else(|| (save / dt / 10.0).round().max(1.0) * dt)
    }
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    pub director_deg: Option<f64>,
    pub q0: Option<f64>,
    /// Uniform director (default) or a disordered start.
    pub nematic: Option<NematicStart>,
    /// The disordered start's amplitude and seed.
    pub disorder: Option<DisorderSpec>,
    pub modes: Option<Vec<ModeSpec>>,
    pub noise: Option<NoiseSpec>,
}

/// `q1, q2` uniform in `[−amplitude, amplitude]`, from `seed`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DisorderSpec {
    pub amplitude: f64,
    pub seed: u64,
}

/// `amplitude·cos(2π m z/lz + n s/R + phase)` added to `field`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModeSpec {
    pub field: FieldName,
    pub amplitude: f64,
    pub m: i64,
    pub n: i64,
    #[serde(default)]
    pub phase: f64,
}

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    pub fields: Vec<FieldName>,
    pub amplitude: f64,
    pub seed: u64,
}

#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearSection {
    pub task: Option<LinearTask>,
    /// Dimensionless thickness `h'`; else derived from `model.h`, `model.R`, `model.nu`.
    pub h_prime: Option<f64>,
    /// Default: the cylinder.
    pub geometry: Option<linear::Geometry>,
    /// Default: the continuum of eq. (11).
    pub modes: Option<ModeSet>,
    /// Stability map: the sign of `ζ`.
    pub activity: Option<linear::Activity>,
    pub zeta_max: Option<f64>,
    pub zeta_count: Option<i64>,
    pub psi_count: Option<i64>,
    /// Spectrum: samples of `φ` on `[−90°, 90°]`.
    pub phi_count: Option<i64>,
    /// Mode: dimensionless axial wavenumber `α' = αR` and circumferential number `n`.
    pub alpha_prime: Option<f64>,
    pub n: Option<i64>,
}

/// `initial.nematic`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NematicStart {
    /// A uniform director `director_deg` with order `q0`.
    #[default]
    Ordered,
    /// `q0 ≈ 0` with `q1, q2` from `initial.disorder`.
    Disordered,
}

/// A field of docs/model.md §1, as manifests name it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FieldName {
    U,
    V,
    W,
    Q1,
    Q2,
}

impl FieldName {
    /// The name the model's initial conditions use (and the run hash holds).
    pub fn as_str(self) -> &'static str {
        match self {
            FieldName::U => "u",
            FieldName::V => "v",
            FieldName::W => "w",
            FieldName::Q1 => "q1",
            FieldName::Q2 => "q2",
        }
    }
}

/// `linear.task`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LinearTask {
    /// Fig. 1d/1e.
    StabilityMap,
    /// Fig. 1f.
    Spectrum,
    /// Fig. 1a–c.
    Mode,
}

/// `linear.modes`: the continuum of eq. (11), or the modes of the periodic
/// domain (`α = 2πm/grid.lz`, integer `n`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ModeSet {
    #[default]
    Continuous,
    Domain,
}

/// An overlay: the same sections, every key optional, applied over the base.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    pub model: Option<ModelSection>,
    pub grid: Option<GridSection>,
    pub time: Option<TimeSection>,
    pub initial: Option<InitialSection>,
    pub linear: Option<LinearSection>,
    pub sweep: Option<toml::Table>,
}

/// Display only: nothing here enters a content hash.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct FigureSection {
    pub kind: FigureKind,
    pub title: Option<String>,
    /// Pixels of the PNG (the SVG uses the same user units).
    pub width: Option<u32>,
    pub height: Option<u32>,
    /// `"#rrggbb"` fills of the stability map.
    pub stable_color: Option<String>,
    pub unstable_color: Option<String>,
    /// Labelled `(ζ, ψ)` points drawn on a map.
    #[serde(default)]
    pub markers: Vec<MarkerSpec>,
    /// Renders: the largest displayed displacement, as a fraction of `R`.
    pub exaggeration: Option<f64>,
    /// Stability maps: the id of an experiment of nonlinear runs whose
    /// classified outcomes are drawn as markers.
    pub simulations: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FigureKind {
    /// Fig. 1d/1e: polar `(ψ, |ζ|)` stability map of a `stability-map` task.
    PolarStabilityMap,
    /// Fig. 1f: `σ(k*, φ)` of the `spectrum` points of the sweep.
    GrowthSpectra,
    /// Fig. 1a–c: a linear mode on the cylinder, with director glyphs.
    ModeRender,
    /// Fig. 2a: the final frame of a run on the cylinder, with director glyphs.
    SurfaceRender,
    /// Fig. 2b: `ψ̄(t)` and `φ̄(t)` of a run, with period and lag.
    OrientationSeries,
    /// Fig. 2d: kymograph of the nematic orientation along `z`.
    Kymograph,
    /// Fig. 2c: classified states of a `(λ, ζ)` sweep.
    StateDiagram,
}

#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerSpec {
    pub label: String,
    pub zeta: f64,
    /// Stability maps: the director angle of the point.
    pub psi_deg: Option<f64>,
    /// State diagrams: the coupling of the point.
    pub lambda: Option<f64>,
    /// State diagrams: the state the paper shows at the point (one of the
    /// classifier's state names), compared with the model's on the figure.
    pub paper: Option<String>,
}
