//! The three kinds of linear-theory result (docs/model.md §5, paper eqs. 9–15):
//! a single mode (Fig. 1a–c), a polar stability map with its onset curve
//! (Fig. 1d, e) and a growth-rate spectrum (Fig. 1f). Growth rates are the
//! dimensionless `σ' = σγR²/(hE)`, activities `ζ/E`.

use crate::{write_described, write_units_convention, Quantity, Result};
use store::attrs::RootAttrs;
use store::{ResultReader, ResultWriter, StoreError};

fn q(name: &'static str, long_name: &'static str, units: &'static str) -> Quantity {
    Quantity { name, long_name, units }
}

fn check_kind(r: &ResultReader, kind: &str) -> Result<()> {
    let found = r.attr_str("kind")?;
    if found == kind {
        Ok(())
    } else {
        Err(StoreError::Format {
            path: r.path().to_path_buf(),
            message: format!("a {found} result where a {kind} was expected"),
        })
    }
}

store::root_attrs! {
    /// The shell of eq. (11): root attributes of every linear result.
    #[derive(Clone, Debug, PartialEq)]
    pub struct ShellAttrs {
        pub h_prime: f64 = "h_prime",
        pub q0: f64 = "q0",
        /// `"cylinder"` or `"flat-plate"`.
        pub geometry: String = "geometry",
    }
}

store::root_attrs! {
    /// `kind = "linear-mode"`: eq. (11) for one mode `(α′, n)`; attributes only.
    #[derive(Clone, Debug, PartialEq)]
    pub struct LinearMode {
        pub sigma: f64 = "sigma",
        /// `k′ = |(α′, n)|`.
        pub k_prime: f64 = "k_prime",
        /// `φ = atan(n/α′)`, rad.
        pub phi: f64 = "phi",
        /// Eq. (12): this mode's own onset.
        pub zeta_c_of_mode: f64 = "zeta_c_of_mode",
        pub zeta: f64 = "zeta",
        pub psi_deg: f64 = "psi_deg",
        pub alpha_prime: f64 = "alpha_prime",
        pub n: i64 = "n",
    }
    nested {
        pub shell: ShellAttrs,
    }
}

impl LinearMode {
    pub const KIND: &'static str = "linear-mode";

    pub fn write(&self, w: &ResultWriter) -> Result<()> {
        write_units_convention(w)?;
        self.write_attrs(w)
    }

    pub fn read(r: &ResultReader) -> Result<LinearMode> {
        check_kind(r, Self::KIND)?;
        LinearMode::read_attrs(r)
    }
}

/// The onset `ζc(ψ)` and its wavevector, per `ψ` cell of a map or per
/// sample angle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Onset {
    pub zeta_c: Vec<f64>,
    pub phi: Vec<f64>,
    pub k: Vec<f64>,
    /// Eq. (15).
    pub closed_form: Vec<f64>,
}

/// `kind = "linear-stability-map"`: `max σ` on a polar `(ψ, |ζ|)` grid.
#[derive(Clone, Debug, PartialEq)]
pub struct StabilityMap {
    pub psi: Vec<f64>,
    pub zeta_abs: Vec<f64>,
    /// `[psi, zeta_abs]` row-major.
    pub sigma_max: Vec<f64>,
    pub phi_at_max: Vec<f64>,
    pub onset: Onset,
    /// Where eq. (15)'s closed form holds, per `ψ` cell.
    pub closed_form_applies: Vec<bool>,
    /// The fixed angles at which the onset is regression-checked.
    pub samples_psi: Vec<f64>,
    pub samples: Onset,
    pub attrs: MapAttrs,
}

store::root_attrs! {
    /// A stability map's root attributes.
    #[derive(Clone, Debug, PartialEq)]
    pub struct MapAttrs {
        /// `"extensile"` or `"contractile"`.
        pub activity: String = "activity",
        /// `"continuous"` or `"domain"`.
        pub modes: String = "modes",
        /// Domain modes: `Lz/R`; absent for continuous modes.
        pub lz_over_r: Option<f64> = "lz_over_R",
    }
    nested {
        pub shell: ShellAttrs,
    }
}

fn onset_quantities(group: &'static str) -> [Quantity; 4] {
    match group {
        "onset" => [
            q(
                "zeta_c",
                "onset activity |ζc| per ψ cell (numerical minimum over modes)",
                "1",
            ),
            q("phi", "wavevector angle φ at the onset", "rad"),
            q("k", "wavenumber k′ = kR at the onset", "1"),
            q("closed_form", "eq. (15) onset ζc = 2√h′ cos 2ψ / q₀", "1"),
        ],
        _ => [
            q("zeta_c", "onset activity ζc at the sample angle", "1"),
            q("phi", "wavevector angle φ at the onset", "rad"),
            q("k", "wavenumber k′ = kR at the onset", "1"),
            q("closed_form", "eq. (15) onset ζc = 2√h′ cos 2ψ / q₀", "1"),
        ],
    }
}

impl StabilityMap {
    pub const KIND: &'static str = "linear-stability-map";

    pub fn write(&self, w: &ResultWriter) -> Result<()> {
        let (np, nzeta) = (self.psi.len(), self.zeta_abs.len());
        write_described(
            w,
            "psi",
            &[np],
            &self.psi,
            &q("psi", "director angle ψ from the cylinder axis", "rad"),
        )?;
        w.set_scale("psi", "psi")?;
        write_described(
            w,
            "zeta_abs",
            &[nzeta],
            &self.zeta_abs,
            &q(
                "zeta_abs",
                "activity magnitude |ζ|/E (the sign is the activity attribute)",
                "1",
            ),
        )?;
        w.set_scale("zeta_abs", "|zeta|")?;
        for (name, data, long) in [
            (
                "sigma_max",
                &self.sigma_max,
                "largest growth rate σγR²/(hE) over all modes",
            ),
            ("phi_at_max", &self.phi_at_max, "wavevector angle φ of the fastest mode"),
        ] {
            let units = if name == "phi_at_max" { "rad" } else { "1" };
            write_described(w, name, &[np, nzeta], data, &q(name, long, units))?;
            w.attach_scale(name, 0, "psi")?;
            w.attach_scale(name, 1, "zeta_abs")?;
        }
        let onset = onset_quantities("onset");
        for (qq, v) in onset.iter().zip(self.onset.columns()) {
            let path = format!("onset/{}", qq.name);
            write_described(w, &path, &[np], v, qq)?;
            w.attach_scale(&path, 0, "psi")?;
        }
        write_described(
            w,
            "onset/closed_form_applies",
            &[np],
            &self.closed_form_applies,
            &q("closed_form_applies", "eq. (15) holds at this ψ", "1"),
        )?;
        w.attach_scale("onset/closed_form_applies", 0, "psi")?;
        write_described(
            w,
            "onset_samples/psi",
            &[self.samples_psi.len()],
            &self.samples_psi,
            &q("psi", "sample director angle ψ", "rad"),
        )?;
        w.set_scale("onset_samples/psi", "psi (samples)")?;
        for (qq, v) in onset_quantities("onset_samples").iter().zip(self.samples.columns()) {
            let path = format!("onset_samples/{}", qq.name);
            write_described(w, &path, &[v.len()], v, qq)?;
            w.attach_scale(&path, 0, "onset_samples/psi")?;
        }
        write_units_convention(w)?;
        self.attrs.write_attrs(w)
    }

    pub fn read(r: &ResultReader) -> Result<StabilityMap> {
        check_kind(r, Self::KIND)?;
        let onset = |g: &str| -> Result<Onset> {
            Ok(Onset {
                zeta_c: r.array_1d(&format!("{g}/zeta_c"))?,
                phi: r.array_1d(&format!("{g}/phi"))?,
                k: r.array_1d(&format!("{g}/k"))?,
                closed_form: r.array_1d(&format!("{g}/closed_form"))?,
            })
        };
        let (shape, sigma_max) = r.array("sigma_max")?;
        let psi = r.array_1d("psi")?;
        let zeta_abs = r.array_1d("zeta_abs")?;
        if shape != [psi.len(), zeta_abs.len()] {
            return Err(StoreError::Format {
                path: r.path().to_path_buf(),
                message: format!(
                    "/sigma_max: shape {shape:?}, expected [{}, {}]",
                    psi.len(),
                    zeta_abs.len()
                ),
            });
        }
        Ok(StabilityMap {
            phi_at_max: r.array("phi_at_max")?.1,
            onset: onset("onset")?,
            closed_form_applies: r.array_bool("onset/closed_form_applies")?,
            samples_psi: r.array_1d("onset_samples/psi")?,
            samples: onset("onset_samples")?,
            attrs: MapAttrs::read_attrs(r)?,
            psi,
            zeta_abs,
            sigma_max,
        })
    }
}

impl Onset {
    fn columns(&self) -> [&Vec<f64>; 4] {
        [&self.zeta_c, &self.phi, &self.k, &self.closed_form]
    }
}

/// `kind = "linear-spectrum"`: `σ(k*(φ), φ)` and `max_k σ` over `φ`.
#[derive(Clone, Debug, PartialEq)]
pub struct Spectrum {
    pub phi: Vec<f64>,
    /// At `k*² = cos²φ/√h′`.
    pub sigma_at_k_star: Vec<f64>,
    pub sigma_max_over_k: Vec<f64>,
    pub attrs: SpectrumAttrs,
}

store::root_attrs! {
    /// A spectrum's root attributes: where it was taken and its peak.
    #[derive(Clone, Debug, PartialEq)]
    pub struct SpectrumAttrs {
        pub zeta: f64 = "zeta",
        pub psi_deg: f64 = "psi_deg",
        /// The refined maximum of `σ(k*, φ)`.
        pub peak_phi: f64 = "peak_phi",
        pub peak_sigma: f64 = "peak_sigma",
        /// `2ψ` wrapped to `(−π/2, π/2]`.
        pub phi_star_closed_form: f64 = "phi_star_closed_form",
    }
    nested {
        pub shell: ShellAttrs,
    }
}

impl Spectrum {
    pub const KIND: &'static str = "linear-spectrum";

    pub fn write(&self, w: &ResultWriter) -> Result<()> {
        let n = self.phi.len();
        write_described(
            w,
            "phi",
            &[n],
            &self.phi,
            &q("phi", "wavevector angle φ = atan(n/(αR))", "rad"),
        )?;
        w.set_scale("phi", "phi")?;
        for (name, data, long) in [
            (
                "sigma_at_k_star",
                &self.sigma_at_k_star,
                "growth rate σγR²/(hE) at k*² = cos²φ/√h′ (eq. 11)",
            ),
            (
                "sigma_max_over_k",
                &self.sigma_max_over_k,
                "largest growth rate σγR²/(hE) over k",
            ),
        ] {
            write_described(w, name, &[n], data, &q(name, long, "1"))?;
            w.attach_scale(name, 0, "phi")?;
        }
        write_units_convention(w)?;
        self.attrs.write_attrs(w)
    }

    pub fn read(r: &ResultReader) -> Result<Spectrum> {
        check_kind(r, Self::KIND)?;
        Ok(Spectrum {
            phi: r.array_1d("phi")?,
            sigma_at_k_star: r.array_1d("sigma_at_k_star")?,
            sigma_max_over_k: r.array_1d("sigma_max_over_k")?,
            attrs: SpectrumAttrs::read_attrs(r)?,
        })
    }
}
