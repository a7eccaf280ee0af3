//! The five fields `u, v, w, q1, q2` (docs/model.md §1), each a row-major
//! `[nz][ns]` array of f64, or of f32 for the single-precision schemes
//! ([`crate::Real`]).

use crate::{Grid, Real};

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
pub struct Fields<T: Real = f64> {
    pub grid: Grid,
    pub u: Vec<T>,
    pub v: Vec<T>,
    pub w: Vec<T>,
    pub q1: Vec<T>,
    pub q2: Vec<T>,
}

impl<T: Real> Fields<T> {
    pub fn zeros(grid: Grid) -> Fields<T> {
        let z = vec![T::ZERO; grid.len()];
        Fields {
            grid,
            u: z.clone(),
            v: z.clone(),
            w: z.clone(),
            q1: z.clone(),
            q2: z,
        }
    }

    pub fn get(&self, f: Field) -> &[T] {
        match f {
            Field::U => &self.u,
            Field::V => &self.v,
            Field::W => &self.w,
            Field::Q1 => &self.q1,
            Field::Q2 => &self.q2,
        }
    }

    pub fn get_mut(&mut self, f: Field) -> &mut Vec<T> {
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
            if let Some((k, x)) = self
                .get(f)
                .iter()
                .map(|x| x.wide())
                .enumerate()
                .find(|(_, x)| !x.is_finite() || x.abs() > limit)
            {
                return Some((f, k / self.grid.ns, k % self.grid.ns, x));
            }
        }
        None
    }

    /// The same state in precision `U`: exact from f32 to f64, rounded to
    /// nearest from f64 to f32 (a single-precision run starts from its
    /// rounded initial state, and resumes from its checkpoint exactly).
    pub fn cast<U: Real>(&self) -> Fields<U> {
        let mut out = Fields::zeros(self.grid);
        self.cast_into(&mut out);
        out
    }

    /// [`Fields::cast`] into existing arrays (the time loop allocates nothing).
    pub fn cast_into<U: Real>(&self, out: &mut Fields<U>) {
        assert_eq!(self.grid, out.grid);
        for f in Field::ALL {
            for (o, x) in out.get_mut(f).iter_mut().zip(self.get(f)) {
                *o = U::of(x.wide());
            }
        }
    }

    /// Every value's bits, field after field, for bit-for-bit comparisons.
    pub fn bits(&self) -> Vec<u64> {
        Field::ALL
            .iter()
            .flat_map(|&f| self.get(f).iter().map(|x| x.bits()))
            .collect()
    }
}
