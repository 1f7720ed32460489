<?xml version="1.0"?>
<!-- Written by rotcal from the model 'rotcal6'. -->
<robot name="rotcal6">
  <link name="link_0">
    <inertial>
      <origin xyz="0 0 0.12" rpy="0 0 0"/>
      <mass value="20"/>
      <inertia ixx="0.25" ixy="0" ixz="0" iyy="0.25" iyz="0" izz="0.2"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.13" rpy="0 0 0"/>
      <geometry><cylinder radius="0.14" length="0.26"/></geometry>
    </collision>
  </link>
  <link name="link_1">
    <inertial>
      <origin xyz="0.04 0 -0.08" rpy="0 0 0"/>
      <mass value="15"/>
      <inertia ixx="0.15" ixy="0" ixz="0" iyy="0.18" iyz="0" izz="0.15"/>
    </inertial>
    <collision>
      <origin xyz="0.05 0 -0.06" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.11" length="0.12"/></geometry>
    </collision>
  </link>
  <link name="link_2">
    <inertial>
      <origin xyz="0.2 0 0.02" rpy="0 0 0"/>
      <mass value="10"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
    <collision>
      <origin xyz="0.225 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><capsule radius="0.075" length="0.45"/></geometry>
    </collision>
  </link>
  <link name="link_3">
    <inertial>
      <origin xyz="0.03 0.12 0" rpy="0 0 0"/>
      <mass value="7"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.08"/>
    </inertial>
    <collision>
      <origin xyz="0.035 0.18 0" rpy="1.5707963267948963 0 0"/>
      <geometry><capsule radius="0.065" length="0.36"/></geometry>
    </collision>
  </link>
  <link name="link_4">
    <inertial>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <link name="link_5">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.003" iyz="0" izz="0.002"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.065"/></geometry>
    </collision>
  </link>
  <link name="link_6">
    <inertial>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0005"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.04" rpy="0 0 0"/>
      <geometry><capsule radius="0.045" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <parent link="link_0"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="1.5707963267948966" effort="250" velocity="3.5"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.15 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.265363707695889" upper="1.265363707695889" effort="250" velocity="3"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0.45 0 0" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.9599310885968813" upper="0.9599310885968813" effort="120" velocity="3.5"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0.035 0.42 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="40" velocity="6.5"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="40" velocity="6.5"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0 0.08 0" rpy="-1.5707963267948966 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="25" velocity="10"/>
  </joint>
</robot>
