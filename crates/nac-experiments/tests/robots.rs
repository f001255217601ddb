//! The built-in experiments on other robots (`robots::for_robot`): which run
//! and which are skipped, trajectories inside the joint limits, the payload
//! frame by name, and a real sweep on the Panda.

use nac_experiments::robots::{ForRobot, RANGE_FRACTION, for_robot, robot_folder_name, shape_for_limits};
use nac_experiments::*;
use nac_multibody::Model;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn arm(file: &str) -> Model {
    Model::from_urdf_file(root().join("assets/robots").join(file)).unwrap()
}

fn adapted(name: &str, robot: &Model, path: &str, frame: Option<&str>) -> Result<ForRobot, ExperimentError> {
    for_robot(&paper::built_in(name).unwrap(), robot, path, frame)
}

/// Every desired position of every round stays inside the limits, with the
/// margin of `RANGE_FRACTION` at the largest amplitude.
fn check_inside_limits(exp: &Experiment, robot: &Model) {
    let reference = exp.reference();
    let n = robot.nv();
    let mut d = nac_control::Desired::zeros(n);
    let steps = (reference.duration() / 0.01) as usize;
    for k in 0..=steps {
        reference.eval(0.01 * k as f64, &mut d);
        for (i, j) in robot.joints().iter().enumerate() {
            let (l, u) = (j.limits.lower, j.limits.upper);
            let margin = 0.5 * (1.0 - RANGE_FRACTION) * (u - l) * (1.0 - 1e-9);
            assert!(
                d.q[i] >= l + margin && d.q[i] <= u - margin,
                "{}: joint {i} at {} outside [{l}, {u}]",
                exp.name,
                d.q[i]
            );
        }
    }
}

#[test]
fn built_in_experiments_on_the_panda_run_inside_its_limits_or_are_skipped() {
    let panda = arm("panda.urdf");
    for name in paper::BUILT_IN {
        match adapted(name, &panda, "assets/robots/panda.urdf", None).unwrap() {
            ForRobot::Run(e) => {
                assert!(!name.starts_with("friction"), "{name} has WAM joint values");
                assert_eq!(e.robot, "assets/robots/panda.urdf");
                check_inside_limits(&e, &panda);
                if let Cases::Payload { frame, .. } = &e.cases {
                    assert_eq!(frame, "panda_link7", "default: the last moving link");
                }
                // Everything else is the built-in experiment's.
                let mut back = (*e).clone();
                back.robot = paper::WAM_URDF.into();
                back.trajectory.joints = None;
                if let Cases::Payload { frame, .. } = &mut back.cases {
                    *frame = "tool_plate_link".into();
                }
                assert_eq!(back, paper::built_in(name).unwrap());
            }
            ForRobot::Skip { reason } => {
                assert!(name.starts_with("friction"), "{name} skipped: {reason}");
                assert!(reason.contains(name) && reason.contains("WAM"), "{reason}");
            }
        }
    }
}

#[test]
fn trajectory_shape_follows_the_limits() {
    // Panda joint 4: [-3.0718, -0.0698], range 3.002 > 2 A / 0.8 = 2 at
    // A = 0.8: full amplitude, centred: top at mid + A.
    let panda = arm("panda.urdf");
    let s = shape_for_limits(&panda, 0.8).unwrap();
    assert_eq!(s.scale, vec![1.0; 7]);
    assert!((s.offset[3] - (0.5 * (-3.0718 - 0.0698) + 0.8)).abs() < 1e-12);
    // Fig. 2's largest amplitude 1.2 rad needs 3 rad of range at 80 %: the
    // Panda's joint 4 (3.002 rad) just fits, joint 2 (3.5256 rad) too.
    let s = shape_for_limits(&panda, 1.2).unwrap();
    assert_eq!(s.scale[3], 1.0);
    // A tighter joint is scaled: 0.8 * range / (2 A).
    let s = shape_for_limits(&panda, 2.0).unwrap();
    assert!((s.scale[3] - RANGE_FRACTION * (3.0718 - 0.0698) / 4.0).abs() < 1e-12);
    // The UR5's +-2 pi and +-pi joints never need scaling at the study's amplitudes.
    let ur5 = arm("ur5.urdf");
    let s = shape_for_limits(&ur5, 1.2).unwrap();
    assert_eq!(s.scale, vec![1.0; 6]);
    assert!((s.offset[2] - 1.2).abs() < 1e-12, "elbow centred on 0: top at +A");
    assert_eq!(robot_folder_name(Path::new("/x/assets/robots/ur5.urdf")), "ur5");
}

#[test]
fn payload_frame_is_chosen_by_name_and_a_wrong_one_is_named() {
    let ur5 = arm("ur5.urdf");
    let ForRobot::Run(e) = adapted("fig3", &ur5, "assets/robots/ur5.urdf", Some("tool0")).unwrap() else {
        panic!("fig3 runs on the UR5")
    };
    assert!(matches!(&e.cases, Cases::Payload { frame, .. } if frame == "tool0"));
    let err = adapted("fig3", &ur5, "assets/robots/ur5.urdf", Some("gripper")).unwrap_err().to_string();
    assert!(err.contains("`gripper` does not exist") && err.contains("tool0") && err.contains("wrist_3_link"), "{err}");
    let err = adapted("fig3", &ur5, "assets/robots/ur5.urdf", Some("base_link")).unwrap_err().to_string();
    assert!(err.contains("fixed to the base"), "{err}");
}

#[test]
fn a_short_sweep_on_the_panda_writes_the_usual_files() {
    let panda = arm("panda.urdf");
    let ForRobot::Run(mut e) = adapted("fig1", &panda, "assets/robots/panda.urdf", None).unwrap() else {
        panic!("fig1 runs on the Panda")
    };
    e.draws = 1;
    e.cases = Cases::Noise { sigmas: vec![0.2] };
    e.trajectory.amplitudes = vec![0.8];
    e.trajectory.period = 1.0;
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nac-robots-test");
    let _ = std::fs::remove_dir_all(&out);
    let robot = load_robot(&e, &root()).unwrap();
    let r = run(&e, &robot, &out, &RunOptions::default(), &mut |_, _| {}).unwrap();
    assert_eq!(r.ran, 4);
    let trials = std::fs::read_to_string(out.join("fig1/trials.csv")).unwrap();
    assert_eq!(trials.lines().next(), Some(TRIALS_HEADER));
    assert_eq!(trials.lines().count(), 5);
    let rows = nac_experiments::results::read_trials(&out.join("fig1/trials.csv")).unwrap();
    assert!(rows.iter().all(|t| !t.diverged && t.rms_deg.is_finite()), "{rows:?}");
    // The geometric laws keep the Panda's estimates consistent here too.
    assert!(rows.iter().filter(|t| t.law.key() != "euclidean").all(|t| t.frac_inconsistent == 0.0));
}
