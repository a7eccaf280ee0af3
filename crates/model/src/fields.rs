//! The five fields `u, v, w, q1, q2` (docs/model.md §1), each a row-major
//! `[nz][ns]` array of f64.

use crate::Grid;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Field {
    U,
    V,
    W,
    Q1,
    Q2,
}

impl Field {
    pub const ALL: [Field; 5] = [Field::U, Field::V, Field::W, Field::Q1, Field::Q2];

    pub fn name(self) -> &'static str {
        match self {
            Field::U => "u",
            Field::V => "v",
            Field::W => "w",
            Field::Q1 => "q1",
            Field::Q2 => "q2",
        }
    }

    pub(crate) fn from_name(name: &str) -> Option<Field> {
        Field::ALL.into_iter().find(|f| f.name() == name)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Fields {
    pub grid: Grid,
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    pub w: Vec<f64>,
    pub q1: Vec<f64>,
    pub q2: Vec<f64>,
}

impl Fields {
    pub fn zeros(grid: Grid) -> Fields {
        let z = vec![0.0; grid.len()];
        Fields {
            grid,
            u: z.clone(),
            v: z.clone(),
            w: z.clone(),
            q1: z.clone(),
            q2: z,
        }
    }

    pub fn get(&self, f: Field) -> &[f64] {
        match f {
            Field::U => &self.u,
            Field::V => &self.v,
            Field::W => &self.w,
            Field::Q1 => &self.q1,
            Field::Q2 => &self.q2,
        }
    }

    pub fn get_mut(&mut self, f: Field) -> &mut Vec<f64> {
        match f {
            Field::U => &mut self.u,
            Field::V => &mut self.v,
            Field::W => &mut self.w,
            Field::Q1 => &mut self.q1,
            Field::Q2 => &mut self.q2,
        }
    }

    /// First non-finite value or value beyond `limit`, as `(field, i, j, value)`.
    pub fn find_bad(&self, limit: f64) -> Option<(Field, usize, usize, f64)> {
        for f in Field::ALL {
            if let Some((k, &x)) = self
                .get(f)
                .iter()
                .enumerate()
                .find(|(_, x)| !x.is_finite() || x.abs() > limit)
            {
                return Some((f, k / self.grid.ns, k % self.grid.ns, x));
            }
        }
        None
    }
}
