<?xml version="1.0"?>
<!--
  ReMeDi 7-DoF arm: the controller's model.
  Kinematics reproduce Table 1 of Kurnicki & Stanczyk (JAMRIS 2/2019) exactly, standard DH
  T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i), theta_4 = q_4 + pi/2.
  Each link frame is the frame just after joint i rotates; joint i+1's origin is
  Tz(d_i) Tx(a_i) Rx(alpha_i) in it (xyz = "a_i 0 d_i", rpy = "alpha_i 0 0"), so the
  frame origins of joint i+1 coincide with DH frame i. Joint 4's origin carries the
  pi/2 offset too: rpy (pi/2, -pi/2, 0) is Rx(pi/2) Rz(pi/2).
  Masses, centres of mass, inertias and limits are estimates: docs/model-parameters.md gives
  each one with its reasoning. The MJCF (remedi_scene.xml) holds the same numbers.
-->
<robot name="remedi_arm">
  <link name="base_link"/>

  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.5" effort="80"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.175" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.04443333333333333" ixy="0" ixz="0" iyy="0.04443333333333333" iyz="0" izz="0.0072"/>
    </inertial>
  </link>

  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.35" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.5" effort="120"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 -0.13" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.01916875" ixy="0" ixz="0" iyy="0.01916875" iyz="0" izz="0.0045375"/>
    </inertial>
  </link>

  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 -0.26" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.5" effort="60"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.004375" ixy="0" ixz="0" iyy="0.04885416666666667" iyz="0" izz="0.04885416666666667"/>
    </inertial>
  </link>

  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="0.4 0 0" rpy="1.5707963267948966 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.6179938779914944" upper="0.17453292519943295" velocity="1.5" effort="60"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.00216" ixy="0" ixz="0" iyy="0.00216" iyz="0" izz="0.00216"/>
    </inertial>
  </link>

  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.5" effort="20"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.022598958333333334" ixy="0" ixz="0" iyy="0.022598958333333334" iyz="0" izz="0.00253125"/>
    </inertial>
  </link>

  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.32" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.5" effort="20"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="-0.0575 0 0" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00096" ixy="0" ixz="0" iyy="0.0018025" iyz="0" izz="0.0018025"/>
    </inertial>
  </link>

  <joint name="joint7" type="revolute">
    <parent link="link6"/><child link="link7"/>
    <origin xyz="-0.115 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.5" effort="10"/>
  </joint>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00019" ixy="0" ixz="0" iyy="0.00019" iyz="0" izz="0.00032"/>
    </inertial>
  </link>

  <!-- DH frame 7: d_7 = 0.03 along joint 7's axis. -->
  <joint name="flange_joint" type="fixed">
    <parent link="link7"/><child link="flange"/>
    <origin xyz="0 0 0.03" rpy="0 0 0"/>
  </joint>
  <link name="flange"/>

  <!-- Six-axis F/T sensor between the flange and the probe mount: a 35 mm disc. -->
  <joint name="ft_sensor_joint" type="fixed">
    <parent link="flange"/><child link="ft_sensor"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ft_sensor">
    <inertial>
      <origin xyz="0 0 0.0175" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.00012552083333333333" ixy="0" ixz="0" iyy="0.00012552083333333333" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <!-- The sensor's measuring frame: its tool-side face. It weighs what hangs below it. -->
  <joint name="ft_frame_joint" type="fixed">
    <parent link="ft_sensor"/><child link="ft_frame"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
  </joint>
  <link name="ft_frame"/>

  <!-- Probe and its mount (the tool), 160 mm from the sensor face to the contact face. -->
  <joint name="probe_joint" type="fixed">
    <parent link="ft_frame"/><child link="probe"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="probe">
    <inertial>
      <origin xyz="0 0 0.07" rpy="0 0 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.0007729166666666667" ixy="0" ixz="0" iyy="0.0008195833333333333" iyz="0" izz="9.916666666666667e-05"/>
    </inertial>
  </link>
  <!-- Tip frame P: centre of the contact face, x along the probe's axis out of the face. -->
  <joint name="tip_joint" type="fixed">
    <parent link="probe"/><child link="tip"/>
    <origin xyz="0 0 0.16" rpy="0 -1.5707963267948966 0"/>
  </joint>
  <link name="tip"/>
</robot>
