//! The layout of every result file, one typed struct per kind: the
//! pipeline, the figures and the fixtures write and read results through
//! these types, so a dataset's name, shape, type, `long_name` and `units`
//! are said once. Root attributes come from one table per struct
//! (`store::root_attrs!`): its writer and reader are generated from the same
//! list of names and types, and the "none" values of earlier formats are
//! read in `store::attrs`; `round_trip` below writes and reads back every
//! layout. (The ParaView view, a file derived from a result, is
//! written by `pipeline::xdmf`; tests read files with h5py and hdf5 directly
//! to check what these types write.)
//!
//! Results are self-describing: every dataset has `long_name` and `units`,
//! each group holds its own coordinates as HDF5 dimension scales
//! (`/fields/{time,z,s}`, `/series/time`, `/lines/{time,z,s}`,
//! `/modes/{time,m,n}`; format 5, [`store::FORMAT_VERSION`]), counts are
//! integers and flags HDF5 booleans. The readers take every earlier format
//! too (formats 1–2: counts stored as `f64`, `git_dirty` a string, the
//! sentinels `tolerance = −1` and `resumed_from_step = −1`, read by
//! `store`'s reader and `store::attrs`; formats 1–4: the frames' times at the root, in
//! `simulation::Run::open`), so a cache computed before needs no
//! recomputation; `tests/self_describing.rs` reads the files of
//! `tests/fixtures/format2/`, written by the format-2 code, and compares
//! them with the same runs written now.
//!
//! Units are the model's own (docs/model.md §4; [`UNITS_CONVENTION`]).

pub mod linear;
pub mod simulation;

pub use model::series::Quantity;
pub use store::FORMAT_VERSION;

/// The root attribute `units_convention` of every format-3 result.
pub const UNITS_CONVENTION: &str = "model units (docs/model.md §4): `length` is the unit of h, R and lz, \
`time` the unit of dt and t_end, `energy` is E·length³, `1` a pure number, `rad` radians; \
growth rates of the linear theory are σγR²/(hE) and activities ζ/E (docs/model.md §5)";

pub type Result<T> = std::result::Result<T, store::StoreError>;

/// Writes `units_convention` on the root group.
fn write_units_convention(w: &store::ResultWriter) -> Result<()> {
    w.attr_str("/", "units_convention", UNITS_CONVENTION)
}

/// A dataset and its description in one call.
fn write_described<T: store::H5Type>(
    w: &store::ResultWriter,
    path: &str,
    shape: &[usize],
    data: &[T],
    q: &Quantity,
) -> Result<()> {
    w.array_nd(path, shape, data)?;
    w.describe(path, q.long_name, q.units)
}

/// Every layout written and read back: each struct's table gives the same
/// value it was given.
#[cfg(test)]
mod round_trip {
    use crate::linear::{LinearMode, MapAttrs, Onset, ShellAttrs, Spectrum, SpectrumAttrs, StabilityMap};
    use crate::simulation::{Failure, Outcome, TimeAttrs};
    use store::attrs::RootAttrs;
    use store::{ResultReader, ResultWriter, Store};

    /// `write` into a committed result of `kind` in a fresh store; `read` it
    /// back (unverified: a record with a failure is never served as a result).
    fn through_a_file<T>(kind: &str, write: impl FnOnce(&ResultWriter), read: impl FnOnce(&ResultReader) -> T) -> T {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let hash = store::content_hash(&serde_json::json!({"round": "trip"}));
        let pending = store.begin(&hash).unwrap();
        write(&pending.writer());
        let prov = store::Provenance {
            hash: hash.clone(),
            kind: kind.into(),
            numerics_version: 1,
            resolved_spec: "{}".into(),
            experiment_id: "t".into(),
            profile: "quick".into(),
            manifest_path: "m.toml".into(),
            manifest_text: String::new(),
            overrides: String::new(),
            threads: 1,
            wall_time_s: 0.0,
            created_utc: store::provenance::now_utc(),
            build: store::BuildInfo::collect(std::path::Path::new(".")),
        };
        pending.commit(&prov).unwrap();
        read(&store.open_unverified(&hash).unwrap())
    }

    fn shell() -> ShellAttrs {
        ShellAttrs {
            h_prime: 1e-4,
            q0: 0.5,
            geometry: "cylinder".into(),
        }
    }

    #[test]
    fn a_linear_mode() {
        let m = LinearMode {
            sigma: 0.125,
            k_prime: 5.0,
            phi: 0.6435,
            zeta_c_of_mode: -0.02,
            zeta: -0.03,
            psi_deg: 45.0,
            alpha_prime: 4.0,
            n: -3,
            shell: shell(),
        };
        let (back, convention) = through_a_file(
            LinearMode::KIND,
            |w| m.write(w).unwrap(),
            |r| (LinearMode::read(r).unwrap(), r.attr_str("units_convention").is_ok()),
        );
        assert_eq!(back, m);
        assert!(convention, "units_convention written");
    }

    fn onset(n: usize, at: f64) -> Onset {
        Onset {
            zeta_c: vec![at; n],
            phi: vec![at + 1.0; n],
            k: vec![at + 2.0; n],
            closed_form: vec![at + 3.0; n],
        }
    }

    #[test]
    fn a_stability_map_with_and_without_a_domain() {
        for lz_over_r in [Some(12.5), None] {
            let m = StabilityMap {
                psi: vec![0.0, 0.5, 1.0],
                zeta_abs: vec![0.1, 0.2],
                sigma_max: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
                phi_at_max: vec![0.0, 0.1, 0.2, 0.3, 0.4, 0.5],
                onset: onset(3, 0.5),
                closed_form_applies: vec![true, false, true],
                samples_psi: vec![0.25, 0.75],
                samples: onset(2, 1.5),
                attrs: MapAttrs {
                    activity: "extensile".into(),
                    modes: if lz_over_r.is_some() { "domain" } else { "continuous" }.into(),
                    lz_over_r,
                    shell: shell(),
                },
            };
            let back = through_a_file(
                StabilityMap::KIND,
                |w| m.write(w).unwrap(),
                |r| StabilityMap::read(r).unwrap(),
            );
            assert_eq!(back, m);
        }
    }

    #[test]
    fn a_spectrum() {
        let s = Spectrum {
            phi: vec![-1.0, 0.0, 1.0],
            sigma_at_k_star: vec![0.1, 0.3, 0.2],
            sigma_max_over_k: vec![0.2, 0.4, 0.3],
            attrs: SpectrumAttrs {
                zeta: 0.05,
                psi_deg: 30.0,
                peak_phi: 0.05,
                peak_sigma: 0.31,
                phi_star_closed_form: 1.047,
                shell: shell(),
            },
        };
        let back = through_a_file(Spectrum::KIND, |w| s.write(w).unwrap(), |r| Spectrum::read(r).unwrap());
        assert_eq!(back, s);
    }

    #[test]
    fn a_runs_time_outcome_and_failure() {
        let time = TimeAttrs {
            scheme: "fd2-rkc2".into(),
            dt: 0.5,
            t_end: 100.0,
            save_every: 10.0,
            series_every: 1.0,
            tolerance: Some(1e-6),
        };
        let fixed = TimeAttrs {
            tolerance: None,
            ..time.clone()
        };
        let outcome = Outcome {
            steps: 200,
            rejected_steps: 3,
            pressure: -1e-3,
            resumed_from_step: Some(120),
        };
        let failure = Failure {
            error: "blew up".into(),
            step: 7,
            time: 3.5,
            field: "w".into(),
            i: 1,
            j: 2,
            value: f64::INFINITY,
        };
        for t in [time, fixed] {
            let back = through_a_file(
                crate::simulation::KIND,
                |w| {
                    t.write_attrs(w).unwrap();
                    outcome.write_attrs(w).unwrap();
                    failure.write_attrs(w).unwrap();
                },
                |r| {
                    (
                        TimeAttrs::read_attrs(r).unwrap(),
                        Outcome::read_attrs(r).unwrap(),
                        Failure::read_attrs(r).unwrap(),
                    )
                },
            );
            assert_eq!(back, (t, outcome.clone(), failure.clone()));
        }
    }
}
