<?xml version="1.0"?>
<!--
  Barrett WAM 7-DOF arm (no hand), fixed base, for the nac adaptive-control study.
  Written for this project from published numbers; see docs/wam7.md for provenance,
  decisions and the numerical checks.

  Sources:
  - Kinematics: Barrett WAM Arm User's Manual D1001 rev. AH.00, DH table
    ("7-DOF WAM frame parameters"), with d7 = 0.06 m, written in the joint-tree
    form of jhu-lcsr/barrett_model (models/components.urdf.xacro, master b58cf4c).
    All revolute axes are +z of the child link frame. The shoulder (DH frame 0)
    is 0.346 m above base_link; tool_plate_link is DH frame 7 (tool plate).
  - Inertials: Barrett "WAM Inertial Specifications" rev. AC-02, as transcribed in
    rdiankov/openrave src/robots/wam7.kinbody.xml (COM and inertia about the COM,
    in DH frame i), except link-1 mass 10.76768767 kg (the value implied by the
    document's origin-form numbers; the OpenRAVE file has the older 8.3936).
    Rotated into these link frames: p = R^T (p_DH - t), I = R^T I_DH R.
    Inertia is about the COM, inertial rpy = 0.
  - Products of inertia are used exactly as published (as Barrett's libbarrett
    does). Their sign is debatable (the document's transfer rule suggests
    +integral(xy dm), the opposite of tensor entries); see docs/wam7.md.
  - Position limits: user manual AH.00 (mechanical stops). Effort [N m] and
    velocity [rad/s]: OpenRAVE wam7.kinbody.xml maxtorque and maxvel.
    No damping or friction.
  - base_link and tool_plate_link carry no inertial on purpose (fixed base;
    tool_plate_link is a frame to attach payloads to).
-->
<robot name="wam7">
  <link name="base_link"/>

  <!-- J1 base yaw -->
  <joint name="base_yaw_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_yaw_link"/>
    <origin xyz="0 0 0.346" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6" upper="2.6" effort="77.3" velocity="1.5708"/>
  </joint>
  <link name="shoulder_yaw_link">
    <inertial>
      <origin xyz="-0.00443422 -0.00066489 -0.12189039" rpy="0 0 0"/>
      <mass value="10.76768767"/>
      <inertia ixx="0.13488033" ixy="-0.00012485" ixz="0.00213041" iyy="0.09046330" iyz="-0.00068555" izz="0.11328369"/>
    </inertial>
  </link>

  <!-- J2 shoulder pitch -->
  <joint name="shoulder_pitch_joint" type="revolute">
    <parent link="shoulder_yaw_link"/>
    <child link="shoulder_pitch_link"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="160.6" velocity="1.0472"/>
  </joint>
  <link name="shoulder_pitch_link">
    <inertial>
      <origin xyz="-0.00236983 -0.01542114 0.03105614" rpy="0 0 0"/>
      <mass value="3.87493756"/>
      <inertia ixx="0.02140958" ixy="-0.00002461" ixz="0.00027172" iyy="0.01558906" iyz="0.00181920" izz="0.01377875"/>
    </inertial>
  </link>

  <!-- J3 shoulder roll (twist) -->
  <joint name="shoulder_yaw_joint" type="revolute">
    <parent link="shoulder_pitch_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" effort="95.6" velocity="2.0944"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0.00674142 0.00003309 0.34249230" rpy="0 0 0"/>
      <mass value="1.80228141"/>
      <inertia ixx="0.05911077" ixy="0.00000738" ixz="0.00249612" iyy="0.05927043" iyz="0.00001767" izz="0.00324550"/>
    </inertial>
  </link>

  <!-- J4 elbow -->
  <joint name="elbow_pitch_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0.045 0 0.55" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.9" upper="3.1" effort="29.4" velocity="2.0944"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.04001488 -0.13271662 -0.00022942" rpy="0 0 0"/>
      <mass value="2.40016804"/>
      <inertia ixx="0.01491672" ixy="0.00150604" ixz="0.00001741" iyy="0.00294463" iyz="0.00002109" izz="0.01482922"/>
    </inertial>
  </link>

  <!-- J5 wrist yaw -->
  <joint name="wrist_yaw_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_yaw_link"/>
    <origin xyz="-0.045 -0.3 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-4.76" upper="1.24" effort="11.6" velocity="4.1888"/>
  </joint>
  <link name="wrist_yaw_link">
    <inertial>
      <origin xyz="0.00008921 0.00435824 -0.00511217" rpy="0 0 0"/>
      <mass value="0.12376019"/>
      <inertia ixx="0.00005029" ixy="-0.00000005" ixz="-0.00000020" iyy="0.00006270" iyz="0.00000359" izz="0.00007582"/>
    </inertial>
  </link>

  <!-- J6 wrist pitch -->
  <joint name="wrist_pitch_joint" type="revolute">
    <parent link="wrist_yaw_link"/>
    <child link="wrist_pitch_link"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.6" upper="1.6" effort="11.6" velocity="4.1888"/>
  </joint>
  <link name="wrist_pitch_link">
    <inertial>
      <origin xyz="-0.00012262 -0.02468336 -0.01703194" rpy="0 0 0"/>
      <mass value="0.41797364"/>
      <inertia ixx="0.00055516" ixy="0.00000074" ixz="0.00000061" iyy="0.00045358" iyz="0.00004590" izz="0.00024367"/>
    </inertial>
  </link>

  <!-- J7 wrist roll (palm) -->
  <joint name="palm_yaw_joint" type="revolute">
    <parent link="wrist_pitch_link"/>
    <child link="wrist_palm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="2.7" velocity="1.0472"/>
  </joint>
  <link name="wrist_palm_link">
    <inertial>
      <origin xyz="-0.00007974 0.00016313 0.05676448" rpy="0 0 0"/>
      <mass value="0.06864753"/>
      <inertia ixx="0.00003773" ixy="-0.00000019" ixz="0" iyy="0.00003806" iyz="0" izz="0.00007408"/>
    </inertial>
  </link>

  <!-- Tool plate = Barrett DH frame 7 (d7 = 0.06). No inertial: payloads attach here. -->
  <joint name="wrist_palm_stump_joint" type="fixed">
    <parent link="wrist_palm_link"/>
    <child link="tool_plate_link"/>
    <origin xyz="0 0 0.06" rpy="0 0 0"/>
  </joint>
  <link name="tool_plate_link"/>
</robot>
