//! The series a run records at every `series_every`: one
//! named column per scalar, declared once with its meaning and units, so
//! that the solver fills a row by name, the work directory stores it in a
//! fixed order and the result file's `/series/<name>` carries the same
//! `long_name` and `units` — no reader indexes a column by position.
//!
//! Units are the model's own (docs/model.md §4): `length` is the unit in which
//! `h`, `R` and `lz` are given, `time` the one of `t_end` and `dt`,
//! `energy` = `E · length³` (the free energy is an integral over the
//! surface of an energy per area), `1` a pure number.

/// A meaning and units: what a dataset's `long_name` and `units` say.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Quantity {
    pub name: &'static str,
    pub long_name: &'static str,
    pub units: &'static str,
}

macro_rules! columns {
    ($( $(#[$doc:meta])* $name:ident: $units:literal, $long:literal; )*) => {
        /// One value per column: `Columns<f64>` is a row, `Columns<Vec<f64>>`
        /// the whole series.
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Columns<T> {
            $( $(#[$doc])* pub $name: T, )*
        }

        /// The columns in their stored order, with their meaning.
        pub const COLUMNS: [Quantity; [$(stringify!($name)),*].len()] = [
            $( Quantity { name: stringify!($name), long_name: $long, units: $units }, )*
        ];

        impl<T> Columns<T> {
            /// In the order of [`COLUMNS`].
            pub fn into_array(self) -> [T; COLUMNS.len()] {
                [$(self.$name),*]
            }

            pub fn from_array(values: [T; COLUMNS.len()]) -> Columns<T> {
                let [$($name),*] = values;
                Columns { $($name),* }
            }

            /// References in the order of [`COLUMNS`].
            pub fn as_array(&self) -> [&T; COLUMNS.len()] {
                [$(&self.$name),*]
            }
        }
    };
}

columns! {
    /// Simulated time of the row.
    time: "time", "simulated time";
    /// The discrete free energy (docs/model.md §3, "Discrete F").
    free_energy: "energy", "free energy F (docs/model.md §3, the discrete fd2 form)";
    /// `Σ(ηu̇² + ηv̇² + γẇ² + (2/Γ)(q̇1² + q̇2²)) dz ds` = `−dF/dt` for `ζ̃ = 0`.
    dissipation: "energy/time", "dissipation Σ(η u̇² + η v̇² + γ ẇ² + (2/Γ)(q̇1² + q̇2²)) dz ds";
    w_mean: "length", "mean radial displacement ⟨w⟩ (positive inward)";
    /// The amplitude of the deformation pattern.
    w_rms: "length", "rms of w − ⟨w⟩";
    psi_mean: "rad", "mean director angle ψ̄ = ½ atan2(⟨q2⟩, ⟨q1⟩) from the cylinder axis";
    trq2_mean: "1", "mean nematic order ⟨Tr Q²⟩ (1 for the ordered state)";
    /// The step that reached the row (the dt history of adaptive runs).
    dt: "time", "time step that reached this row";
    phi_w: "rad", "deformation orientation: principal axis of ⟨∇w ∇wᵀ⟩ from the cylinder axis";
    w_anisotropy: "1", "anisotropy (λ₁ − λ₂)/(λ₁ + λ₂) of ⟨∇w ∇wᵀ⟩ (1 for stripes)";
    mean_order: "1", "√2 |⟨Q⟩| (1 for a uniform ordered director)";
    uniformity: "1", "director uniformity |⟨Q⟩| / ⟨|Q|⟩ (1 uniform, small for a mosaic)";
}

impl<T> Columns<T> {
    /// `(quantity, value)` in stored order.
    pub fn named(&self) -> impl Iterator<Item = (&'static Quantity, &T)> {
        COLUMNS.iter().zip(self.as_array())
    }
}

impl Columns<Vec<f64>> {
    /// Rows as columns.
    pub fn from_rows<'a>(rows: impl IntoIterator<Item = &'a Columns<f64>>) -> Columns<Vec<f64>> {
        let mut out: [Vec<f64>; COLUMNS.len()] = Default::default();
        for r in rows {
            for (c, v) in out.iter_mut().zip(r.as_array()) {
                c.push(*v);
            }
        }
        Columns::from_array(out)
    }

    pub fn len(&self) -> usize {
        self.time.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_order_round_trips_and_names_are_unique() {
        let row = Columns::from_array(std::array::from_fn(|k| k as f64));
        assert_eq!(row.time, 0.0);
        assert_eq!(row.uniformity, (COLUMNS.len() - 1) as f64);
        assert_eq!(row.clone().into_array(), std::array::from_fn(|k| k as f64));
        let mut names: Vec<_> = COLUMNS.iter().map(|q| q.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), COLUMNS.len());
        let series = Columns::from_rows([&row, &row]);
        assert_eq!(series.w_rms, vec![4.0, 4.0]);
        assert_eq!(series.named().nth(4).unwrap().0.name, "w_rms");
    }
}
