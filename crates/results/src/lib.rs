//! The layout of every result file, one typed struct per kind: the
//! pipeline, the figures and the fixtures write and read results through
//! these types, so a dataset's name, shape, type, `long_name` and `units`
//! are said once. (The ParaView view, a file derived from a result, is
//! written by `xtask::xdmf`; tests read files with h5py and hdf5 directly
//! to check what these types write.)
//!
//! Results are self-describing: every dataset has `long_name` and `units`,
//! each group holds its own coordinates as HDF5 dimension scales
//! (`/fields/{time,z,s}`, `/series/time`, `/lines/{time,z,s}`,
//! `/modes/{time,m,n}`; format 5, [`store::FORMAT_VERSION`]), counts are
//! integers and flags HDF5 booleans. The readers take every earlier format
//! too (formats 1–2: counts stored as `f64`, `git_dirty` a string, the
//! sentinels `tolerance = −1` and `resumed_from_step = −1`; formats 1–4:
//! the frames' times at the root), so a cache computed before needs no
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
