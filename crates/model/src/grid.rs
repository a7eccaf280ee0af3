//! The doubly periodic grid of docs/model.md §1: `z_i = i·dz` (`dz = Lz/nz`),
//! `s_j = j·ds` (`ds = 2πR/ns`), stored row-major with `s` fastest.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    pub nz: usize,
    pub ns: usize,
    /// Axial length `Lz`.
    pub lz: f64,
    /// Cylinder radius: the circumference is `2πR`.
    pub radius: f64,
}

impl Grid {
    pub fn new(nz: usize, ns: usize, lz: f64, radius: f64) -> Grid {
        assert!(
            nz >= 4 && ns >= 4,
            "the fd2 stencils need at least 4 points per direction"
        );
        Grid { nz, ns, lz, radius }
    }
    pub fn len(&self) -> usize {
        self.nz * self.ns
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    pub fn dz(&self) -> f64 {
        self.lz / self.nz as f64
    }
    pub fn ds(&self) -> f64 {
        2.0 * std::f64::consts::PI * self.radius / self.ns as f64
    }
    /// Area element `dz·ds` of the discrete integrals.
    pub(crate) fn cell_area(&self) -> f64 {
        self.dz() * self.ds()
    }
    pub fn z(&self) -> Vec<f64> {
        (0..self.nz).map(|i| i as f64 * self.dz()).collect()
    }
    pub fn s(&self) -> Vec<f64> {
        (0..self.ns).map(|j| j as f64 * self.ds()).collect()
    }
}
