//! `cargo xtask inspect URDF`: loads a robot description as the study
//! would and prints what the loader made of it ([`nac_multibody::UrdfReport`]):
//! the joints and their types and limits, each body's mass, centre-of-mass
//! offset and consistency margin, the total mass, and the warnings
//! (massless bodies, nearly inconsistent inertias, merged fixed links, mimic
//! joints). Consistency is not enforced here, so an inconsistent file is
//! shown with its margins rather than refused; the study's loader refuses it.

use nac_multibody::{Model, UrdfOptions, UrdfReport};
use std::path::Path;

/// The report of the URDF file at `path`.
///
/// # Errors
/// The loader's message (naming the file, link or joint) if the file cannot
/// be loaded at all.
pub fn inspect(path: &Path) -> Result<UrdfReport, String> {
    Model::from_urdf_file_reported(path, &UrdfOptions { check_consistency: false })
        .map(|(_, report)| report)
        .map_err(|e| e.to_string())
}

/// Runs `cargo xtask inspect URDF`.
///
/// # Errors
/// A message for the user.
pub fn run_inspect(args: &[String]) -> Result<(), String> {
    let [path] = args else {
        return Err("usage: cargo xtask inspect URDF".into());
    };
    let report = inspect(Path::new(path))?;
    print!("{report}");
    if Model::from_urdf_file(path).is_err() {
        println!("note: the study refuses this file as it is (a link is physically inconsistent); see the warnings");
    }
    Ok(())
}
