//! The figure pipeline as a library: manifests → content-hashed results →
//! observables → figures and regression checks. The caller passes a
//! [`Context`] (where things live, and a [`Control`]: interruption, threads,
//! progress); `xtask` is one such caller, the tests are others.
//!
//! Stages: [`catalog`] and [`selection`] find the manifests a target names,
//! [`resolved`] resolves and hashes their points, [`ensure`] computes what is
//! missing (through [`compute`] and [`simulate`], here or by [`slurm`]),
//! [`plan`] and [`dry_run`] say what that would be, [`point`] finds
//! one run from what a person types, [`gc`] clears what no
//! manifest reaches. Reductions: [`analyse`] (the classifier's verdict),
//! [`observables`] and [`regression`]. Products: [`render`] ([`panels`],
//! [`linear_panels`]), [`movie`], [`report`], [`xdmf`], [`fixture`].
//! Orchestration: [`reproduce`] and [`regression_check`].

pub mod analyse;
pub mod catalog;
pub mod compute;
pub mod context;
pub mod control;
pub mod dry_run;
pub mod ensure;
pub mod errors;
pub mod fixture;
pub mod gc;
pub mod job;
pub mod linear_panels;
pub mod movie;
pub mod observables;
pub mod panels;
pub mod plan;
pub mod point;
pub mod regression;
pub mod regression_check;
pub mod render;
pub mod report;
pub mod reproduce;
pub mod resolved;
pub mod selection;
pub mod simulate;
pub mod slurm;
pub mod speed;
pub mod verify;
pub mod xdmf;

pub use context::Context;
pub use control::{Control, Display};
