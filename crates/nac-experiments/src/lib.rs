//! The experiments of Lee, Wensing and Park, "A Natural Adaptive Control Law
//! for Robot Manipulators" (ICRA 2018), sec. V, as data, and the machinery to
//! run them: Monte-Carlo trials on rayon workers, seeded per trial so that
//! results do not depend on the thread count, written as CSV in a fixed
//! order, resumable after interruption, and splittable into shards.
//!
//! - [`Experiment`]: a study a user can build, change, and save or load as
//!   TOML; [`paper`] holds the paper's Figures 1-3 and our gain study.
//! - [`enumerate`] and [`run_trial`]: the trials of an experiment.
//! - [`run`] and [`merge`]: the sweep and the joining of shards.
//! - [`results`]: the one reader of the results files and the statistics
//!   over draws (used by the summary and by the figures).
//! - [`robots`]: the built-in experiments on another robot.
//! - [`bad_prior`]: the `bad-prior` experiment (wrong payload guesses;
//!   direct, composite and indirect schemes), with its own TOML and CSV.
//! - [`summary`]: tables and the paper's claims checked against the CSV.
//!
//! This crate and `xtask` are the only ones that write files.

pub mod bad_prior;
mod error;
mod output;
pub mod paper;
mod realism;
pub mod results;
pub mod robots;
mod runner;
mod spec;
pub mod summary;
mod trial;

pub use bad_prior::{BadPriorExperiment, Scheme};
pub use error::ExperimentError;
pub use output::{ROUNDS_HEADER, TIMESERIES_HEADER, TIMING_HEADER, TRIALS_EXTRA_COLUMNS, TRIALS_HEADER};
pub use realism::{
    FrictionLawSpec, JointAdaptationSpec, JointMode, JointValues, PerJoint, PlantSpec, SensingSpec, TorqueLimits,
};
pub use runner::{
    BATCH_WIDTHS, DEFAULT_AHEAD, FieldDifference, RunOptions, RunReport, Shard, default_batch, differing_fields,
    experiment_dir, merge, run,
};
pub use spec::{
    Adapted, Cases, ControllerSpec, Experiment, GainSpec, PayloadSpec, ShapeSpec, SimSpec, TrajectoryJoints,
    TrajectorySpec,
};
pub use trial::{Trial, TrialOutput, TrialSpace, draw_seed, enumerate, models, run_batch, run_stream, run_trial};

/// Loads the robot of an experiment, resolving a relative path against
/// `workspace_root`.
///
/// # Errors
/// [`ExperimentError::Model`] if the URDF cannot be loaded.
pub fn load_robot(exp: &Experiment, workspace_root: &std::path::Path) -> Result<nac_multibody::Model, ExperimentError> {
    let path = std::path::Path::new(&exp.robot);
    let path = if path.is_absolute() { path.to_path_buf() } else { workspace_root.join(path) };
    nac_multibody::Model::from_urdf_file(&path)
        .map_err(|source| ExperimentError::Model { experiment: exp.name.clone(), source })
}
