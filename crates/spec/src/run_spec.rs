//! A resolved run spec: everything that changes the numbers of one result,
//! and nothing else. Its canonical JSON, with the numerical version of the code
//! that computes it, is what the store hashes (DESIGN.md, "The hash").

use linear::stability_map::{MapGrid, Modes};
use linear::{Activity, Shell};
use serde::{Deserialize, Serialize};

/// Deserialises from what it serialises to, so a job carries its spec to
/// another machine in a plan; the content hash of the
/// read-back spec is checked against the job's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum RunSpec {
    /// Fig. 1d/1e: numerical maximum growth rate on a polar grid, onset curves.
    LinearStabilityMap {
        shell: Shell,
        activity: Activity,
        modes: Modes,
        grid: MapGrid,
    },
    /// Fig. 1f: `σ(k*, φ)` at one `(ζ, ψ)`.
    LinearSpectrum {
        shell: Shell,
        zeta: f64,
        psi_deg: f64,
        phi_count: usize,
    },
    /// Fig. 1a–c: one mode `(α', n)` of eq. (11) at `(ζ, ψ)`.
    LinearMode {
        shell: Shell,
        zeta: f64,
        psi_deg: f64,
        alpha_prime: f64,
        n: i64,
    },
    /// A nonlinear run of the shell model (docs/model.md §1–4).
    Simulation {
        #[serde(flatten)]
        sim: Box<solver::SimSpec>,
    },
}

impl RunSpec {
    pub fn kind(&self) -> &'static str {
        match self {
            RunSpec::LinearStabilityMap { .. } => "linear-stability-map",
            RunSpec::LinearSpectrum { .. } => "linear-spectrum",
            RunSpec::LinearMode { .. } => "linear-mode",
            RunSpec::Simulation { .. } => "simulation",
        }
    }

    /// Version of the code that turns this spec into numbers.
    pub fn numerics_version(&self) -> u32 {
        match self {
            RunSpec::LinearStabilityMap { .. } | RunSpec::LinearSpectrum { .. } | RunSpec::LinearMode { .. } => {
                linear::NUMERICS_VERSION
            }
            RunSpec::Simulation { sim } => solver::numerics_version(sim),
        }
    }

    /// The value whose canonical encoding is hashed.
    pub fn hash_input(&self) -> serde_json::Value {
        serde_json::json!({
            "spec": self,
            "kind": self.kind(),
            "numerics_version": self.numerics_version(),
        })
    }
}
