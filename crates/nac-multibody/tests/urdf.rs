//! URDF loading: the bundled WAM against the Barrett DH model, hand-computed
//! parameters for rotated and offset inertials and fixed joints, and one small
//! bad file per error, checking the error kind and that it names the culprit.

mod common;

use common::*;
use nac_multibody::*;
use nac_spatial::{Mat3, Se3, Vec3, rot_x, rot_z};

// ---------------------------------------------------------------------------
// The WAM against the Barrett DH model (user manual AH.00, AC-02 inertials).

/// Standard DH: `T = Rz(theta) Tz(d) Tx(a) Rx(alpha)`.
fn dh(theta: f64, d: f64, a: f64, alpha: f64) -> Se3 {
    Se3::from_rotation(rot_z(theta)) * Se3::from_translation(Vec3::new(a, 0.0, d)) * Se3::from_rotation(rot_x(alpha))
}

/// (a, alpha, d) of the 7-DOF WAM, d7 = 0.06.
const DH: [(f64, f64, f64); 7] = [
    (0.0, -std::f64::consts::FRAC_PI_2, 0.0),
    (0.0, std::f64::consts::FRAC_PI_2, 0.0),
    (0.045, -std::f64::consts::FRAC_PI_2, 0.55),
    (-0.045, std::f64::consts::FRAC_PI_2, 0.0),
    (0.0, -std::f64::consts::FRAC_PI_2, 0.3),
    (0.0, std::f64::consts::FRAC_PI_2, 0.0),
    (0.0, 0.0, 0.06),
];

/// Mass and centre of mass in DH frame i (AC-02 set, link-1 mass 10.76768767).
const COM_DH: [(f64, [f64; 3]); 7] = [
    (10.76768767, [-0.00443422, 0.12189039, -0.00066489]),
    (3.87493756, [-0.00236983, 0.03105614, 0.01542114]),
    (1.80228141, [-0.03825858, 0.20750770, 0.00003309]),
    (2.40016804, [0.00498512, -0.00022942, 0.13271662]),
    (0.12376019, [0.00008921, 0.00511217, 0.00435824]),
    (0.41797364, [-0.00012262, -0.01703194, 0.02468336]),
    (0.06864753, [-0.00007974, 0.00016313, -0.00323552]),
];

#[test]
fn wam_centres_of_mass_match_the_dh_model() {
    let model = wam();
    assert_eq!(model.nv(), 7);
    let mut data = Data::new(&model);
    let tool = model.frame("tool_plate_link").expect("tool plate frame");
    let mut r = rng(17);
    for _ in 0..300 {
        let q = uniform_vec(&mut r, 7, std::f64::consts::PI);
        forward_kinematics(&model, &mut data, &q).unwrap();
        let mut t = Se3::from_translation(Vec3::new(0.0, 0.0, 0.346));
        for i in 0..7 {
            let (a, alpha, d) = DH[i];
            t = t * dh(q[i], d, a, alpha);
            let (m, c) = COM_DH[i];
            let com_dh = t.act_point(&Vec3::from(c));
            let inertia = model.inertia(i);
            let com_ours = data.body_pose(i).act_point(&inertia.com());
            assert!((com_ours - com_dh).norm() < 1e-12, "link {i}: {com_ours} vs {com_dh}");
            assert!((inertia.mass - m).abs() < 1e-12);
        }
        let tool_pose = frame_pose(&data, &tool);
        assert!((tool_pose.to_homogeneous() - t.to_homogeneous()).norm() < 1e-12, "tool plate pose");
    }
    let total: f64 = (0..7).map(|i| model.inertia(i).mass).sum();
    assert!((total - 19.45546).abs() < 1e-5);
}

#[test]
fn wam_limits_and_names_are_read() {
    let model = wam();
    assert_eq!(model.name(), "wam7");
    assert_eq!(model.base_name(), "base_link");
    assert_eq!(model.body_name(0), "shoulder_yaw_link");
    assert_eq!(model.joint(3).name, "elbow_pitch_joint");
    let l = model.joint(3).limits;
    assert_eq!((l.lower, l.upper, l.effort), (-0.9, 3.1, 29.4));
    assert_eq!(model.gravity(), &Vec3::new(0.0, 0.0, -9.81));
}

// ---------------------------------------------------------------------------
// Hand-computed parameters.

const ROTATED_OFFSET: &str = r#"<robot name="hand">
  <link name="base"/>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="body"/>
    <origin xyz="0 0 1" rpy="0 0 0"/><axis xyz="0 0 2"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="body">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>
      <mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="weld" type="fixed">
    <parent link="body"/><child link="tool"/>
    <origin xyz="0 0 0.5" rpy="0 0 0"/>
  </joint>
  <link name="tool">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
</robot>"#;

#[test]
fn rotated_offset_inertial_and_fixed_joint_give_hand_computed_phi() {
    let model = Model::from_urdf_str(ROTATED_OFFSET, &UrdfOptions::default()).unwrap();
    assert_eq!(model.nv(), 1);
    // Body: yaw 90 deg turns (0.01, 0.02, 0.03) into (0.02, 0.01, 0.03) about the COM;
    // the COM at (0.1, 0, 0) adds m (y^2 + z^2, x^2 + z^2, x^2 + y^2) = (0, 0.02, 0.02).
    // Tool (fixed, merged): 1 kg at (0.1, 0, 0.5) with 0.001 about its COM adds
    // (0.001 + 0.25, 0.001 + 0.26, 0.001 + 0.01) and I_zx = -m x z = -0.05.
    let expected = [3.0, 0.3, 0.0, 0.5, 0.271, 0.291, 0.061, 0.0, 0.0, -0.05];
    let phi = model.link_params(0);
    for (k, e) in expected.iter().enumerate() {
        assert!((phi[k] - e).abs() < 1e-14, "phi[{k}] = {} expected {e}", phi[k]);
    }
    // The axis was normalised and the merged link is a frame.
    assert_eq!(model.joint(0).axis(), &Vec3::z());
    let tool = model.frame("tool").unwrap();
    assert_eq!(tool.body, Some(0));
    assert!((tool.placement.trans - Vec3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
}

#[test]
fn payload_attached_at_a_frame_adds_its_parameters() {
    let mut model = Model::from_urdf_str(ROTATED_OFFSET, &UrdfOptions::default()).unwrap();
    let before = *model.link_params(0);
    // A 1 kg point-like cube at the tool frame's origin: adds h = (0, 0, 0.5).
    let cube = nac_spd::Shape::Box { sides: [0.1, 0.1, 0.1] }.params(1.0).unwrap();
    assert_eq!(model.attach("tool", &cube).unwrap(), 0);
    let added = model.link_params(0) - before;
    assert!((added[0] - 1.0).abs() < 1e-15 && (added[3] - 0.5).abs() < 1e-15);
    assert!((added[4] - (1.0 * 0.02 / 12.0 + 0.25)).abs() < 1e-14);
    assert!(model.attach("nope", &cube).unwrap_err().to_string().contains("nope"));
    assert!(model.attach("base", &cube).unwrap_err().to_string().contains("base"));
}

#[test]
fn branched_urdf_with_prismatic_joint_loads() {
    let text = r#"<robot name="tree">
      <link name="root"/>
      <joint name="a" type="continuous"><parent link="root"/><child link="trunk"/><axis xyz="0 0 1"/></joint>
      <link name="trunk"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <joint name="b" type="prismatic"><parent link="trunk"/><child link="left"/><origin xyz="0.2 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="10" velocity="1"/></joint>
      <link name="left"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <joint name="c" type="revolute"><parent link="trunk"/><child link="right"/><origin xyz="-0.2 0 0" rpy="0.3 0 0"/><axis xyz="0 1 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
      <link name="right"><inertial><mass value="0.5"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
    </robot>"#;
    let model = Model::from_urdf_str(text, &UrdfOptions::default()).unwrap();
    assert_eq!(model.nv(), 3);
    assert_eq!(model.parents(), &[None, Some(0), Some(0)]);
    assert_eq!(model.joint(1).kind, JointKind::Prismatic);
    assert!(model.joint(0).limits.upper.is_infinite());
    assert!((model.joint(2).axis().norm() - 1.0).abs() < 1e-15);
}

// ---------------------------------------------------------------------------
// One bad file per error.

fn load(text: &str) -> ModelError {
    Model::from_urdf_str(text, &UrdfOptions::default()).expect_err("the file is bad")
}

const INERTIAL: &str =
    r#"<inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial>"#;

fn robot(body: &str) -> String {
    format!("<robot name=\"bad\">{body}</robot>")
}

fn link(name: &str) -> String {
    format!("<link name=\"{name}\">{INERTIAL}</link>")
}

fn joint(name: &str, kind: &str, parent: &str, child: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
    )
}

#[test]
fn missing_file_names_the_path() {
    let err = Model::from_urdf_file("/nonexistent/dir/robot.urdf").unwrap_err();
    assert!(matches!(err, ModelError::Unreadable { .. }));
    assert!(err.to_string().contains("/nonexistent/dir/robot.urdf"), "{err}");
}

#[test]
fn malformed_xml_names_the_file() {
    let dir = std::env::temp_dir().join(format!("nac-urdf-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("broken.urdf");
    std::fs::write(&path, "<robot name=\"x\"><link name=\"a\"></robot").unwrap();
    let err = Model::from_urdf_file(&path).unwrap_err();
    assert!(matches!(err, ModelError::Parse { .. }), "{err:?}");
    assert!(err.to_string().contains("broken.urdf"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn two_roots_are_named() {
    let err = load(&robot(&format!("{}{}{}{}", link("a"), link("b"), link("c"), joint("j", "revolute", "a", "b"))));
    assert!(matches!(err, ModelError::Roots { .. }));
    let msg = err.to_string();
    assert!(msg.contains("\"a\"") && msg.contains("\"c\""), "{msg}");
}

#[test]
fn a_link_with_two_parents_is_a_loop() {
    let text = robot(&format!(
        "{}{}{}{}{}{}",
        link("base"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "a"),
        joint("j2", "revolute", "base", "b"),
        joint("j3", "revolute", "a", "b")
    ));
    let err = load(&text);
    assert!(matches!(err, ModelError::Loop { .. }));
    let msg = err.to_string();
    assert!(msg.contains("`b`") && msg.contains("j2") && msg.contains("j3"), "{msg}");
}

#[test]
fn a_detached_cycle_is_a_loop() {
    // base -> c is a tree; a -> b -> a is a cycle with no root of its own.
    let text = robot(&format!(
        "{}{}{}{}{}{}{}",
        link("base"),
        link("c"),
        link("a"),
        link("b"),
        joint("j0", "revolute", "base", "c"),
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "b", "a")
    ));
    let err = load(&text);
    assert!(matches!(err, ModelError::Loop { .. }), "{err:?}");
    assert!(err.to_string().contains("cycle"), "{err}");
}

#[test]
fn unsupported_joint_types_are_named() {
    for kind in ["floating", "planar"] {
        let err = load(&robot(&format!("{}{}{}", link("base"), link("a"), joint("free", kind, "base", "a"))));
        assert!(matches!(err, ModelError::UnsupportedJoint { .. }), "{kind}: {err:?}");
        let msg = err.to_string();
        assert!(msg.contains("`free`") && msg.contains(kind), "{msg}");
    }
}

#[test]
fn joint_moving_only_a_link_without_inertia_is_named() {
    let text = robot(&format!("{}<link name=\"ghost\"/>{}", link("base"), joint("j", "revolute", "base", "ghost")));
    let err = load(&text);
    assert!(matches!(err, ModelError::SingularJoint { .. }), "{err:?}");
    assert!(err.to_string().contains("`ghost`") && err.to_string().contains("`j`"), "{err}");
}

#[test]
fn inconsistent_inertia_is_named_and_can_be_allowed() {
    let bad = r#"<link name="crooked"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.3"/></inertial></link>"#;
    let text = robot(&format!("{}{}{}", link("base"), bad, joint("j", "revolute", "base", "crooked")));
    let err = load(&text);
    assert!(matches!(err, ModelError::InconsistentInertia { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(msg.contains("`crooked`") && msg.contains("triangle"), "{msg}");
    let model = Model::from_urdf_str(&text, &UrdfOptions { check_consistency: false }).unwrap();
    assert_eq!(model.nv(), 1);
    // Negative mass is reported as such.
    let neg = bad.replace("value=\"1\"", "value=\"-1\"").replace("0.3", "0.1");
    let err = load(&robot(&format!("{}{}{}", link("base"), neg, joint("j", "revolute", "base", "crooked"))));
    assert!(err.to_string().contains("mass -1 is not positive"), "{err}");
}

#[test]
fn unknown_and_duplicate_names_are_reported() {
    let err = load(&robot(&format!("{}{}", link("base"), joint("j", "revolute", "base", "missing"))));
    assert!(matches!(err, ModelError::UnknownLink { .. }));
    assert!(err.to_string().contains("`missing`") && err.to_string().contains("`j`"));
    let err = load(&robot(&format!("{}{}{}", link("base"), link("base"), link("a"))));
    assert!(matches!(err, ModelError::DuplicateName { kind: "link", .. }), "{err:?}");
    let err = load(&robot(&format!(
        "{}{}{}{}{}",
        link("base"),
        link("a"),
        link("b"),
        joint("j", "revolute", "base", "a"),
        joint("j", "revolute", "a", "b")
    )));
    assert!(matches!(err, ModelError::DuplicateName { kind: "joint", .. }), "{err:?}");
}

#[test]
fn zero_axis_is_named() {
    let text = robot(&format!("{}{}{}", link("base"), link("a"), joint("j", "revolute", "base", "a")))
        .replace("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 0\"/>");
    let err = load(&text);
    assert!(matches!(err, ModelError::BadAxis { .. }), "{err:?}");
    assert!(err.to_string().contains("`j`"));
}

#[test]
fn missing_axis_defaults_to_x() {
    let text = robot(&format!("{}{}{}", link("base"), link("a"), joint("j", "revolute", "base", "a")))
        .replace("<axis xyz=\"0 0 1\"/>", "");
    let model = Model::from_urdf_str(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(model.joint(0).axis(), &Vec3::x());
}

#[test]
fn only_fixed_joints_is_an_empty_model() {
    let err = load(&robot(&format!("{}{}{}", link("base"), link("a"), joint("j", "fixed", "base", "a"))));
    assert!(matches!(err, ModelError::Empty { .. }), "{err:?}");
}

#[test]
fn built_in_code_equals_loaded_from_file() {
    // The same one-link arm two ways.
    let phi = nac_spatial::Inertia::from_mass_com_inertia(1.0, Vec3::zeros(), Mat3::identity() * 0.1).to_phi();
    let mut b = ModelBuilder::new("bad");
    b.add_body("a", None, "j", JointKind::Revolute, Vec3::z(), Se3::identity(), JointLimits::NONE, phi).unwrap();
    let built = b.build(true).unwrap();
    let loaded = Model::from_urdf_str(
        &robot(&format!("{}{}{}", link("base"), link("a"), joint("j", "revolute", "base", "a"))),
        &UrdfOptions::default(),
    )
    .unwrap();
    assert!(max_diff(&built.params(), &loaded.params()) < 1e-15);
    let mut d1 = Data::new(&built);
    let mut d2 = Data::new(&loaded);
    let t1 = rnea(&built, &mut d1, &[0.3], &[0.2], &[0.1]).unwrap().to_vec();
    let t2 = rnea(&loaded, &mut d2, &[0.3], &[0.2], &[0.1]).unwrap().to_vec();
    assert!(max_diff(&t1, &t2) < 1e-15);
}

#[test]
fn joint_dynamics_become_friction_parameters() {
    let text = robot(&format!(
        "{}{}{}{}{}",
        link("base"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "a")
            .replace("</joint>", "<dynamics damping=\"0.7\" friction=\"1.25\"/></joint>"),
        joint("j2", "revolute", "a", "b")
    ));
    let model = Model::from_urdf_str(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(*model.joint_params(0), JointParams { armature: 0.0, viscous: 0.7, coulomb: 1.25 });
    assert_eq!(*model.joint_params(1), JointParams::ZERO);
    assert!(model.has_friction() && !model.has_armature());
    assert_eq!(model.joint_param_vector(), vec![0.0, 0.7, 1.25, 0.0, 0.0, 0.0]);
}

#[test]
fn negative_joint_dynamics_are_named() {
    for (attrs, what) in [("damping=\"-0.1\"", "viscous -0.1"), ("friction=\"-2\"", "coulomb -2")] {
        let text = robot(&format!(
            "{}{}{}",
            link("base"),
            link("a"),
            joint("elbow", "revolute", "base", "a").replace("</joint>", &format!("<dynamics {attrs}/></joint>"))
        ));
        let err = load(&text);
        assert!(matches!(err, ModelError::InvalidJointParameter { .. }), "{err:?}");
        let msg = err.to_string();
        assert!(msg.contains("`elbow`") && msg.contains(what) && msg.contains("<string>"), "{msg}");
    }
}

#[test]
fn joint_parameters_set_in_code_are_checked() {
    let mut model = wam();
    let good = JointParams { armature: 0.2, viscous: 0.0, coulomb: 0.5 };
    model.set_joint_params(3, good).unwrap();
    assert_eq!(model.armature(3), 0.2);
    for bad in [
        JointParams { armature: -1e-9, ..good },
        JointParams { viscous: f64::NAN, ..good },
        JointParams { coulomb: f64::INFINITY, ..good },
    ] {
        let err = model.set_joint_params(2, bad).unwrap_err();
        assert!(matches!(err, ModelError::InvalidJointParameter { .. }), "{err:?}");
        assert!(err.to_string().contains(&format!("`{}`", model.joint(2).name)), "{err}");
    }
    assert_eq!(*model.joint_params(2), JointParams::ZERO, "a refused value leaves the joint unchanged");
    assert!(model.set_joint_params(7, good).is_err());
}
