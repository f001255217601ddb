//! Library half of `cargo xtask`: the pieces of project automation that are
//! worth testing on their own.
//!
//! - [`plot`]: renders the study's figures (PNG and SVG) from the CSV files
//!   written by the experiment sweeps. It reads CSV only and never runs a
//!   simulation.
//! - [`study`]: the `sweep`, `merge`, `reproduce` and `show` commands, on
//!   top of `nac-experiments`.

pub mod plot;
pub mod study;
