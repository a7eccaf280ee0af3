//! The content-addressed result store: canonical hashing of specs, HDF5
//! result files that appear under their final name only when complete, and
//! the provenance every result carries. It knows nothing of physics: it
//! hashes any JSON value and stores named arrays and attributes.

pub mod digest;
pub mod hash;
pub mod lock;
pub mod provenance;
pub mod result;

pub use hash::{canonical_json, content_hash};
pub use provenance::{BuildInfo, Provenance};
pub use result::{
    EntryState, PendingResult, ResultReader, ResultWriter, Store, StoreError, Verification, FORMAT_VERSION,
};
