//! Physical parameters with the defaults of the paper's simulations
//! (docs/model.md §4). Names are the ASCII of the paper's symbols.

use serde::{Deserialize, Serialize};

/// Radial pressure `p` (docs/model.md §4 Decision).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Pressure {
    /// A fixed `p` in model units.
    Value(f64),
    /// `p = −N⁰_ss/R = −ζ h q1⁰/R`, with `q1⁰` the mean initial `q1`: the
    /// prebuckling state of the linear theory is then in radial balance.
    Balanced,
}

/// Everything in `[model]`: docs/model.md §2–3 symbols, §4 defaults.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct ModelParams {
    /// Young's modulus `E`; `zeta`, `lambda` are in units of it.
    pub E: f64,
    /// Poisson ratio `ν`, in `(−1, ½)`.
    pub nu: f64,
    /// Shell thickness `h`.
    pub h: f64,
    /// Cylinder radius `R`.
    pub R: f64,
    /// Frank constant `L`.
    pub L: f64,
    /// Nematic ordering strength `A`.
    pub A: f64,
    /// In-plane friction `η`.
    pub eta: f64,
    /// Radial friction `γ`.
    pub gamma: f64,
    /// Rotational mobility `Γ`.
    pub Gamma: f64,
    /// Effective activity `ζ = ζ̃ − λ` (> 0 extensile).
    pub zeta: f64,
    /// Strain–nematic coupling `λ`.
    pub lambda: f64,
    pub pressure: Pressure,
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            E: 1.0,
            nu: 0.3,
            h: 1.0,
            R: 100.0,
            L: 0.5,
            A: 1.0,
            eta: 1.0,
            gamma: 1.0,
            Gamma: 1.0,
            zeta: 0.0,
            lambda: 0.0,
            pressure: Pressure::Value(0.0),
        }
    }
}

impl ModelParams {
    /// The names of the scalar parameters, in the order of
    /// [`ModelParams::scalars`]: the one list the result files' `model_*`
    /// attributes and the sweepable `[model]` keys are made from.
    pub const SCALAR_NAMES: [&'static str; 11] =
        ["E", "nu", "h", "R", "L", "A", "eta", "gamma", "Gamma", "zeta", "lambda"];

    /// The scalar parameters, in the order of [`ModelParams::SCALAR_NAMES`].
    pub fn scalars(&self) -> [f64; 11] {
        [
            self.E,
            self.nu,
            self.h,
            self.R,
            self.L,
            self.A,
            self.eta,
            self.gamma,
            self.Gamma,
            self.zeta,
            self.lambda,
        ]
    }

    /// The activity `ζ/E` of docs/model.md §5 and the paper's Fig. 1–2 axes
    /// (`ζ` is stored in absolute units).
    pub fn zeta_over_e(&self) -> f64 {
        self.zeta / self.E
    }

    /// The coupling `λ/E` of the paper's Fig. 2 state diagram.
    pub fn lambda_over_e(&self) -> f64 {
        self.lambda / self.E
    }

    /// The paper's rate unit `hE/(γR²)`: a growth rate is `σ = σ′ · rate_unit`
    /// with `σ′` of eq. (11).
    pub fn rate_unit(&self) -> f64 {
        self.h * self.E / (self.gamma * self.R * self.R)
    }

    /// Flexural rigidity `D = E h³ / (12 (1 − ν²))` (docs/model.md §2).
    pub fn rigidity(&self) -> f64 {
        self.E * self.h.powi(3) / (12.0 * (1.0 - self.nu * self.nu))
    }

    /// Dimensionless thickness `h' = (h/R)² / (12 (1 − ν²))` (docs/model.md §5).
    pub fn h_prime(&self) -> f64 {
        (self.h / self.R).powi(2) / (12.0 * (1.0 - self.nu * self.nu))
    }

    /// The classical axisymmetric buckling wavelength of the cylinder under
    /// axial compression, `λc = 2π √(R h) / (12(1 − ν²))^¼` (34.6 at docs/model.md
    /// §4's `R = 100, h = 1, ν = 0.3`): in docs/model.md §5's units `k* = h'^(−¼)/R`
    /// at `φ = 0`. The scale against which the classifier's band of pattern
    /// wavelengths is set.
    pub fn classical_wavelength(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.R * self.h_prime().powf(0.25)
    }
}
