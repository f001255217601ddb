//! Library half of `cargo xtask`: the pieces of project automation that are
//! worth testing on their own.
//!
//! - [`plot`]: renders the study's figures (PNG and SVG) from the CSV files
//!   written by the experiment sweeps. It reads CSV only and never runs a
//!   simulation.
//! - [`identify`] and [`samples_csv`]: the `identify` and `record`
//!   commands (geometric identification from a samples file, and a
//!   simulated exciting run to make one), on top of `nac-identify`.
//! - [`inspect`]: `cargo xtask inspect URDF`, what the loader made of a
//!   robot description.
//! - [`study`]: the `sweep`, `merge`, `reproduce` and `show` commands, on
//!   top of `nac-experiments`.

pub mod identify;
pub mod inspect;
pub mod plot;
pub mod samples_csv;
pub mod study;
