//! Initial conditions (docs/model.md §4 names): a uniform director at
//! angle `ψ₀` with order `q₀`, or a disordered nematic (`q1, q2`
//! independent and uniform in `[−a, a]` about zero, docs/model.md §4's "q0 = 0
//! plus seeded noise"), Fourier modes `a·cos(2π m z/Lz + n s/R + φ)` on any
//! field, and seeded noise.
//!
//! Noise is uniform in `[−a, a]`, drawn from ChaCha8 seeded with the
//! manifest's seed, field by field in the listed order and point by point
//! in row-major order, on one thread: the same numbers whatever the thread
//! count of the run. The disorder draws from stream 1 of ChaCha8 at its own
//! seed (noise uses stream 0), so one seed can drive both without the two
//! being the same numbers.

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

/// A disordered nematic: `q1, q2` uniform in `[−amplitude, amplitude]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Disorder {
    pub amplitude: f64,
    pub seed: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Initial {
    /// Uniform director (ignored with `disorder`).
    pub director_deg: f64,
    pub q0: f64,
    /// Replaces the uniform director when present.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub disorder: Option<Disorder>,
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
        match &self.disorder {
            None => {
                let psi = self.director_deg.to_radians();
                f.q1.fill(self.q0 * (2.0 * psi).cos());
                f.q2.fill(self.q0 * (2.0 * psi).sin());
            }
            Some(d) => {
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(d.seed);
                rng.set_stream(1);
                for x in f.q1.iter_mut().chain(f.q2.iter_mut()) {
                    *x = d.amplitude * symmetric_unit(&mut rng);
                }
            }
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn disordered(seed: u64, noise_seed: u64) -> Fields {
        Initial {
            director_deg: 0.0,
            q0: 0.0,
            disorder: Some(Disorder { amplitude: 0.1, seed }),
            modes: vec![],
            noise: Some(Noise {
                fields: vec!["w".into()],
                amplitude: 0.1,
                seed: noise_seed,
            }),
        }
        .build(Grid::new(64, 64, 64.0, 100.0))
    }

    #[test]
    fn a_disordered_start_is_uniform_noise_about_zero_independent_of_the_noise() {
        let f = disordered(3, 3);
        for q in [&f.q1, &f.q2] {
            let n = q.len() as f64;
            let mean = q.iter().sum::<f64>() / n;
            let var = q.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
            assert!(q.iter().all(|x| x.abs() <= 0.1));
            // U[−a, a]: mean 0 ± a/√(3n), variance a²/3.
            assert!(mean.abs() < 4.0 * 0.1 / (3.0 * n).sqrt(), "mean {mean}");
            assert!((var / (0.01 / 3.0) - 1.0).abs() < 0.05, "variance {var}");
        }
        // Same seed for the disorder and the noise on w: different numbers
        // (stream 1 against stream 0), uncorrelated.
        let corr: f64 = f.q1.iter().zip(&f.w).map(|(a, b)| a * b).sum::<f64>()
            / (f.q1.iter().map(|a| a * a).sum::<f64>() * f.w.iter().map(|b| b * b).sum::<f64>()).sqrt();
        assert!(corr.abs() < 0.05, "correlation {corr}");
        // The seed selects the realisation; the noise seed does not move it.
        assert_eq!(disordered(3, 9).q1, f.q1);
        assert_ne!(disordered(4, 3).q1, f.q1);
    }
}
