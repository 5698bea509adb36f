<?xml version="1.0"?>
<!--
  Zhao, Wang and Guo's planar dual-arm robot (sec. 4) as a URDF, for DualArmPlant3D: the planar
  special case of the 3D plant. Every joint axis is along z and every centroid in the x-y plane, so
  a motion that starts in the plane stays in it; with DualArmPlant's default parameters and the
  DualArmPlant3D parameters of components.interfaces.ZHAO_PLANAR_3D the two plants are the same system.

  Base: 100 kg, Izz = 200 kg m2, its link frame at its centroid. Arms: three links of 1 m (masses
  15, 10, 5 kg, Izz 0.3, 0.2, 0.1 kg m2, centroids at mid-link), shoulders at (-1.5, 0) m (arm 1,
  Zhao's left arm) and (1.5, 0) m (arm 2). Tool frames at the tips of the third links, with the
  third link's attitude. The out-of-plane moments (Ixx, Iyy) are set equal to Izz: they play no
  part in a planar motion (DualArmPlant gives its bodies the same diagonal tensor).
-->
<robot name="zhao_planar">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="100"/>
      <inertia ixx="200" ixy="0" ixz="0" iyy="200" iyz="0" izz="200"/>
    </inertial>
  </link>
  <!-- arm 1 -->
  <joint name="arm1_joint1" type="revolute">
    <parent link="base"/>
    <child link="arm1_link1"/>
    <origin xyz="-1.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="100" velocity="2"/>
  </joint>
  <link name="arm1_link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="15"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <joint name="arm1_joint2" type="revolute">
    <parent link="arm1_link1"/>
    <child link="arm1_link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="100" velocity="2"/>
  </joint>
  <link name="arm1_link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <joint name="arm1_joint3" type="revolute">
    <parent link="arm1_link2"/>
    <child link="arm1_link3"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="100" velocity="2"/>
  </joint>
  <link name="arm1_link3">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="arm1_tool_joint" type="fixed">
    <parent link="arm1_link3"/>
    <child link="arm1_tool"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="arm1_tool"/>
  <!-- arm 2 -->
  <joint name="arm2_joint1" type="revolute">
    <parent link="base"/>
    <child link="arm2_link1"/>
    <origin xyz="1.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="100" velocity="2"/>
  </joint>
  <link name="arm2_link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="15"/>
      <inertia ixx="0.3" ixy="0" ixz="0" iyy="0.3" iyz="0" izz="0.3"/>
    </inertial>
  </link>
  <joint name="arm2_joint2" type="revolute">
    <parent link="arm2_link1"/>
    <child link="arm2_link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="100" velocity="2"/>
  </joint>
  <link name="arm2_link2">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <joint name="arm2_joint3" type="revolute">
    <parent link="arm2_link2"/>
    <child link="arm2_link3"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="100" velocity="2"/>
  </joint>
  <link name="arm2_link3">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="arm2_tool_joint" type="fixed">
    <parent link="arm2_link3"/>
    <child link="arm2_tool"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="arm2_tool"/>
</robot>
