<?xml version="1.0"?>
<!--
  Textbook two-link planar arm in the vertical x-z plane (test fixture for nac).
  Gravity: g = 9.81 m/s^2 along -z of base_link. Base fixed.

  Joint angles q1, q2 are measured from the +x axis towards +z (both joint axes
  are 0 -1 0, so a positive angle lifts the arm); q2 is relative to link 1.
  joint1 at the base origin, joint2 at x = l1 on link 1, tip frame at x = l2 on link 2.

  Closed-form model parameters (I1, I2 = inertia about the COM for rotation
  about the y axis, i.e. iyy):
    m1 = 1.0 kg   l1 = 1.0 m   lc1 = 0.5 m   I1 = 1/12 kg m^2
    m2 = 0.5 kg   l2 = 0.8 m   lc2 = 0.4 m   I2 = m2 l2^2 / 12 = 0.08/3 kg m^2
  (other diagonal entries: link 1 ixx = 0.001, izz = 1/12; link 2 ixx = 0.0005,
   izz = 0.08/3; all products of inertia zero; they do not enter planar dynamics.)

  With c2 = cos q2, s2 = sin q2, c1 = cos q1, c12 = cos(q1 + q2):
    M11 = m1 lc1^2 + I1 + m2 (l1^2 + lc2^2 + 2 l1 lc2 c2) + I2 = 0.94 + 0.4 c2
    M12 = M21 = m2 (lc2^2 + l1 lc2 c2) + I2 = 0.32/3 + 0.2 c2
    M22 = m2 lc2^2 + I2 = 0.32/3
    h = m2 l1 lc2 s2 = 0.2 s2
    C = [[-h qd2, -h (qd1 + qd2)], [h qd1, 0]]   (Christoffel form, Mdot - 2C skew)
    g1 = g ((m1 lc1 + m2 l1) c1 + m2 lc2 c12) = g (1.0 c1 + 0.2 c12)
    g2 = g m2 lc2 c12 = g 0.2 c12
  Triangle inequalities (about the COM): link 1 margins 0.001, 0.001, 1/6 - 0.001;
  link 2 margins 0.0005, 0.0005, 0.16/3 - 0.0005 (all > 0, positive definite).
-->
<robot name="planar2">
  <link name="base_link"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.08333333333333333" iyz="0" izz="0.08333333333333333"/>
    </inertial>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="100" velocity="10"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0005" ixy="0" ixz="0" iyy="0.02666666666666667" iyz="0" izz="0.02666666666666667"/>
    </inertial>
  </link>

  <joint name="tip_joint" type="fixed">
    <parent link="link2"/>
    <child link="tip_link"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip_link"/>
</robot>
