//! Initial conditions (issue 3, MODEL.md §4 names): a uniform director at
//! angle `ψ₀` with order `q₀`, Fourier modes `a·cos(2π m z/Lz + n s/R + φ)` on
//! any field, and seeded noise.
//!
//! Noise is uniform in `[−a, a]`, drawn from ChaCha8 seeded with the
//! manifest's seed, field by field in the listed order and point by point
//! in row-major order, on one thread: the same numbers whatever the thread
//! count of the run.

use crate::{Field, Fields, Grid};
use rand_chacha::rand_core::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Mode {
    pub field: String,
    pub amplitude: f64,
    pub m: i64,
    pub n: i64,
    pub phase: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Noise {
    pub fields: Vec<String>,
    pub amplitude: f64,
    pub seed: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Initial {
    pub director_deg: f64,
    pub q0: f64,
    pub modes: Vec<Mode>,
    pub noise: Option<Noise>,
}

fn field(name: &str) -> Field {
    Field::from_name(name).unwrap_or_else(|| panic!("unknown field {name:?} (the manifest layer validates names)"))
}

/// A uniform double in `[−1, 1)` from 53 random bits.
fn symmetric_unit(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    let bits = rng.next_u64() >> 11;
    2.0 * (bits as f64 / (1u64 << 53) as f64) - 1.0
}

impl Initial {
    pub fn build(&self, grid: Grid) -> Fields {
        let mut f = Fields::zeros(grid);
        let psi = self.director_deg.to_radians();
        f.q1.fill(self.q0 * (2.0 * psi).cos());
        f.q2.fill(self.q0 * (2.0 * psi).sin());
        let (z, s) = (grid.z(), grid.s());
        for md in &self.modes {
            let target = f.get_mut(field(&md.field));
            let kz = 2.0 * std::f64::consts::PI * md.m as f64 / grid.lz;
            let ks = md.n as f64 / grid.radius;
            for (i, zi) in z.iter().enumerate() {
                for (j, sj) in s.iter().enumerate() {
                    target[i * grid.ns + j] += md.amplitude * (kz * zi + ks * sj + md.phase).cos();
                }
            }
        }
        if let Some(n) = &self.noise {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(n.seed);
            for name in &n.fields {
                for x in f.get_mut(field(name)).iter_mut() {
                    *x += n.amplitude * symmetric_unit(&mut rng);
                }
            }
        }
        f
    }
}
