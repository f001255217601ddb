//! Library half of `cargo xtask`: the pieces of project automation that are
//! worth testing on their own.
//!
//! - [`plot`]: renders the study's figures (PNG and SVG) from the CSV files
//!   written by the experiment sweeps. It reads CSV only and never runs a
//!   simulation.
//! - [`inspect`]: `cargo xtask inspect URDF`, what the loader made of a
//!   robot description.
//! - [`study`]: the `sweep`, `merge`, `reproduce` and `show` commands, on
//!   top of `nac-experiments`.

pub mod inspect;
pub mod plot;
pub mod study;
