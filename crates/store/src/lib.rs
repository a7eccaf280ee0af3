//! The content-addressed result store: canonical hashing of specs, HDF5
//! result files that appear under their final name only when complete, and
//! the provenance every result carries. It knows nothing of physics: it
//! hashes any JSON value and stores named arrays and attributes.

pub mod attrs;
pub mod digest;
pub mod error;
pub mod hash;
pub mod lock;
pub mod provenance;
pub mod result;
pub mod scales;

pub use error::StoreError;
pub use hash::{canonical_json, content_hash, sha256_hex};
/// Element types a dataset may hold (`f64`, `f32`, `bool`, integers).
pub use hdf5::H5Type;
pub use provenance::{BuildInfo, Provenance};
pub use result::{
    open_h5, refuse_inside, verify_file, EntryState, H5Mode, PendingResult, ResultReader, ResultWriter, SetAside,
    Store, Verification, FORMAT_VERSION,
};
