<?xml version="1.0"?>
<!-- point: a differential-drive robot of radius 0.15 m and height 0.3 m.
     Frame origin on the floor under the centre, x forward, y left. The body cylinder is the
     footprint disc, 0.01 m above the floor. Two wheels (radius 0.03 m, track 0.22 m) carry
     it; frictionless front and rear ball casters 2 mm clear of the floor stop it tipping.
     The lidar sits 0.15 m up. -->
<robot name="point">
  <material name="body"><color rgba="0.60 0.60 0.65 1"/></material>
  <material name="rubber"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="sensor"><color rgba="0.9 0.1 0.1 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0525" ixy="0" ixz="0" iyy="0.0525" iyz="0" izz="0.045"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.3"/></geometry>
      <material name="body"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.16" rpy="0 0 0"/>
      <geometry><cylinder radius="0.15" length="0.3"/></geometry>
    </collision>
  </link>

  <link name="left_wheel">
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.16667e-05" ixy="0" ixz="0" iyy="9e-05" iyz="0" izz="5.16667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.11 0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.3" velocity="100"/>
  </joint>

  <link name="right_wheel">
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="5.16667e-05" ixy="0" ixz="0" iyy="9e-05" iyz="0" izz="5.16667e-05"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.03" length="0.02"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.11 0.03" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="0.3" velocity="100"/>
  </joint>

  <link name="front_caster">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="4.5e-06" ixy="0" ixz="0" iyy="4.5e-06" iyz="0" izz="4.5e-06"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
  </link>
  <joint name="front_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_caster"/>
    <origin xyz="0.11 0 0.017" rpy="0 0 0"/>
  </joint>

  <link name="rear_caster">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="4.5e-06" ixy="0" ixz="0" iyy="4.5e-06" iyz="0" izz="4.5e-06"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.015"/></geometry>
    </collision>
  </link>
  <joint name="rear_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rear_caster"/>
    <origin xyz="-0.11 0 0.017" rpy="0 0 0"/>
  </joint>

  <link name="lidar_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="2.66667e-05" ixy="0" ixz="0" iyy="2.66667e-05" iyz="0" izz="4e-05"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
      <material name="sensor"/>
    </visual>
  </link>
  <joint name="lidar_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidar_link"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
</robot>
