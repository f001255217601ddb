//! The tolerant loader on small fixture files (`tests/fixtures/`): each
//! tolerated case loads, gives sound dynamics and is reported; each refused
//! case gets its typed error naming the joint.

mod common;

use common::*;
use nac_multibody::*;

fn fixture(name: &str) -> String {
    format!("{}/tests/fixtures/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn load(name: &str) -> (Model, UrdfReport) {
    Model::from_urdf_file_reported(fixture(name), &UrdfOptions::default())
        .unwrap_or_else(|e| panic!("{name} should load: {e}"))
}

fn refuse(name: &str) -> ModelError {
    match Model::from_urdf_file(fixture(name)) {
        Ok(_) => panic!("{name} should be refused"),
        Err(e) => e,
    }
}

/// ABA inverts RNEA and the mass matrix is positive-definite at random states.
fn check_dynamics(model: &Model) {
    let mut data = Data::new(model);
    let mut r = rng(5);
    let n = model.nv();
    for _ in 0..20 {
        let (q, qd, qdd) = (uniform_vec(&mut r, n, 1.5), uniform_vec(&mut r, n, 1.0), uniform_vec(&mut r, n, 1.0));
        let tau = rnea(model, &mut data, &q, &qd, &qdd).unwrap().to_vec();
        let back = aba(model, &mut data, &q, &qd, &tau).unwrap().to_vec();
        assert!(max_diff(&back, &qdd) < 1e-9 * (1.0 + max_abs(&qdd)), "{back:?} vs {qdd:?}");
        let m = crba(model, &mut data, &q).unwrap().clone();
        assert!(m.clone().cholesky().is_some(), "M(q) not positive-definite: {m}");
    }
}

/// The single revolute arm of the fixtures, built in code: the tolerated
/// files must give exactly its parameters.
fn one_link_arm() -> Vec<f64> {
    let text = r#"<robot name="plain"><link name="base"/><link name="arm"><inertial><origin xyz="0.05 0.01 0.2" rpy="0.1 0.2 0.3"/><mass value="2.0"/><inertia ixx="0.03" ixy="0.001" ixz="0" iyy="0.025" iyz="0" izz="0.01"/></inertial></link><joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="50" velocity="2"/></joint></robot>"#;
    Model::from_urdf_str(text, &UrdfOptions::default()).unwrap().params()
}

#[test]
fn texture_without_filename_loads() {
    let (model, report) = load("texture_without_filename.urdf");
    assert_eq!(model.nv(), 1);
    assert_eq!(model.params(), one_link_arm());
    // The top-level <material>; the one inside <visual> went with it.
    assert_eq!(report.ignored.get("material"), Some(&1), "{:?}", report.ignored);
    assert_eq!(report.ignored.get("visual"), Some(&1));
    check_dynamics(&model);
}

#[test]
fn gazebo_transmission_and_sensor_blocks_load() {
    let (model, report) = load("gazebo_block.urdf");
    assert_eq!(model.params(), one_link_arm());
    for (element, count) in
        [("gazebo", 2), ("transmission", 1), ("sensor", 1), ("collision", 1), ("safety_controller", 1)]
    {
        assert_eq!(report.ignored.get(element), Some(&count), "{element}: {:?}", report.ignored);
    }
    assert_eq!(model.joint(0).limits.upper, 2.0, "the joint's own fields are kept");
}

#[test]
fn massless_intermediate_link_loads_and_is_reported() {
    let (model, report) = load("massless_intermediate.urdf");
    assert_eq!(model.nv(), 2);
    assert!(model.link_params(0).iter().all(|x| *x == 0.0));
    assert_eq!(report.bodies[0].margin, None);
    assert_eq!(report.bodies[0].mass, 0.0);
    assert!(report.warnings.contains(&UrdfWarning::MasslessBody { link: "shoulder_virtual".into() }), "{report}");
    assert!((report.moving_mass() - 2.0).abs() < 1e-15);
    check_dynamics(&model);
    // Both joints move the upper arm: the yaw joint's inertia is the arm's
    // about the vertical axis, positive at every configuration.
    let mut data = Data::new(&model);
    let m = crba(&model, &mut data, &[0.3, -0.7]).unwrap();
    assert!(m[(0, 0)] > 1e-3 && m[(1, 1)] > 1e-3, "{m}");
}

#[test]
fn mimic_joint_loads_as_an_independent_joint() {
    let (model, report) = load("mimic_joint.urdf");
    assert_eq!(model.nv(), 2, "both fingers are joints");
    assert_eq!(report.joints[1].kind, "prismatic");
    let mimic = report.joints[1].mimic.as_ref().expect("mimic recorded");
    assert_eq!((mimic.joint.as_str(), mimic.multiplier, mimic.offset), ("finger_left", 1.0, 0.0));
    assert_eq!(report.joints[0].mimic, None);
    assert!(
        report
            .warnings
            .contains(&UrdfWarning::MimicJoint { joint: "finger_right".into(), mimics: "finger_left".into() })
    );
    check_dynamics(&model);
    // Each finger's mass is felt by its own joint only (parallel branches).
    let mut data = Data::new(&model);
    let m = crba(&model, &mut data, &[0.01, 0.02]).unwrap();
    assert!((m[(0, 0)] - 0.1).abs() < 1e-12 && (m[(1, 1)] - 0.1).abs() < 1e-12 && m[(0, 1)] == 0.0, "{m}");
}

#[test]
fn floating_and_planar_joints_are_refused_by_name() {
    for kind in ["floating", "planar"] {
        let err = refuse(&format!("{kind}_joint.urdf"));
        assert!(
            matches!(&err, ModelError::UnsupportedJoint { joint, .. } if *joint == format!("free_{kind}")),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(msg.contains(&format!("`free_{kind}`")) && msg.contains("fixed base") && msg.contains(kind), "{msg}");
    }
}

#[test]
fn massless_leaf_makes_its_joint_singular() {
    let err = refuse("massless_leaf.urdf");
    match &err {
        ModelError::SingularJoint { joint, link, value, .. } => {
            assert_eq!((joint.as_str(), link.as_str()), ("wrist", "empty_tip"));
            assert_eq!(*value, 0.0);
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("`wrist`"), "{err}");
}

#[test]
fn a_point_mass_on_the_axis_is_singular_but_armature_makes_it_regular() {
    let mut point = nac_spatial::Vec10::zeros();
    point[0] = 1.0; // 1 kg at the joint origin: no inertia about the axis.
    let build = |armature: f64| {
        let mut b = ModelBuilder::new("point");
        b.add_body(
            "bead",
            None,
            "spin",
            JointKind::Revolute,
            nac_spatial::Vec3::z(),
            nac_spatial::Se3::identity(),
            JointLimits::NONE,
            point,
        )
        .unwrap();
        b.set_joint_params(0, JointParams { armature, viscous: 0.0, coulomb: 0.0 }).unwrap();
        b.build(false)
    };
    assert!(matches!(build(0.0), Err(ModelError::SingularJoint { ref joint, .. }) if joint == "spin"));
    let model = build(0.01).expect("the rotor's inertia is felt by the joint");
    let mut data = Data::new(&model);
    let qdd = aba(&model, &mut data, &[0.0], &[0.0], &[0.02]).unwrap();
    assert!((qdd[0] - 2.0).abs() < 1e-12);
}

#[test]
fn malformed_xml_names_the_line_in_the_users_file() {
    let text = "<robot name=\"r\">\n<material name=\"m\">\n<texture/>\n</material>\n<link name=\"a\">\n</robot>\n";
    let err = Model::from_urdf_str(text, &UrdfOptions::default()).unwrap_err();
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
    assert!(err.to_string().contains("line 6"), "{err}");
}

/// The masses written in a URDF file, read with a plain text scan (not the
/// loader): `<mass value="...">` of every link, and of the root link.
fn file_masses(path: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    text.match_indices("<mass value=\"")
        .map(|(i, m)| {
            let rest = &text[i + m.len()..];
            rest[..rest.find('"').unwrap()].parse::<f64>().unwrap()
        })
        .collect()
}

#[test]
fn bundled_panda_and_ur5_load_with_their_known_kinematics_and_masses() {
    // (file, joints, base link mass as written, frame, its position at q = 0)
    // Panda at q = 0: flange (panda_link8) at x = a4 = 0.088, z = 0.333 +
    // 0.316 + 0.384 - 0.107 = 0.926 (Franka's DH table). UR5 at q = 0:
    // ee_link at (a2 + a3, d4 + d6, d1 - d5) = (0.81725, 0.19145, -0.005491)
    // (Universal Robots' DH parameters; ROS base turned by pi about z).
    let cases = [
        ("panda.urdf", 7, 0.629769, "panda_link8", [0.088, 0.0, 0.926]),
        ("ur5.urdf", 6, 4.0, "ee_link", [0.81725, 0.19145, -0.005491]),
    ];
    for (file, n, base_mass, frame, at) in cases {
        let (model, report) = Model::from_urdf_file_reported(asset(file), &UrdfOptions::default()).unwrap();
        assert_eq!(model.nv(), n, "{file}");
        let total: f64 = file_masses(&asset(file)).iter().sum();
        assert!((report.moving_mass() + report.base_mass - total).abs() < 1e-12, "{file}: {report}");
        assert!((report.base_mass - base_mass).abs() < 1e-12, "{file}");
        assert!(report.bodies.iter().all(|b| b.margin.is_some_and(|m| m > 0.0)), "{file}: all consistent");
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &vec![0.0; n]).unwrap();
        let p = frame_pose(&data, &model.frame(frame).unwrap()).trans;
        let want = nac_spatial::Vec3::from(at);
        assert!((p - want).norm() < 1e-9, "{file}: {frame} at {p}, expected {want}");
    }
}
