<?xml version="1.0"?>
<!-- tugger: a differential-drive robot of radius 0.55 m and height 0.6 m.
     Frame origin on the floor under the centre, x forward, y left. The body cylinder is the
     footprint disc, 0.01 m above the floor. Two wheels (radius 0.1 m, track 0.84 m) carry
     it; frictionless front and rear ball casters 2 mm clear of the floor stop it tipping.
     The lidar sits 0.3 m up. -->
<robot name="tugger">
  <material name="body"><color rgba="0.30 0.65 0.30 1"/></material>
  <material name="rubber"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="sensor"><color rgba="0.9 0.1 0.1 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.31" rpy="0 0 0"/>
      <mass value="120"/>
      <inertia ixx="12.675" ixy="0" ixz="0" iyy="12.675" iyz="0" izz="18.15"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.31" rpy="0 0 0"/>
      <geometry><cylinder radius="0.55" length="0.6"/></geometry>
      <material name="body"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.31" rpy="0 0 0"/>
      <geometry><cylinder radius="0.55" length="0.6"/></geometry>
    </collision>
  </link>

  <link name="left_wheel">
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.008125" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.008125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.42 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="15" velocity="100"/>
  </joint>

  <link name="right_wheel">
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.008125" ixy="0" ixz="0" iyy="0.015" iyz="0" izz="0.008125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.05"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.42 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="15" velocity="100"/>
  </joint>

  <link name="front_caster">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0006"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="front_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_caster"/>
    <origin xyz="0.42 0 0.052" rpy="0 0 0"/>
  </joint>

  <link name="rear_caster">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.0006" ixy="0" ixz="0" iyy="0.0006" iyz="0" izz="0.0006"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.05"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.05"/></geometry>
    </collision>
  </link>
  <joint name="rear_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rear_caster"/>
    <origin xyz="-0.42 0 0.052" rpy="0 0 0"/>
  </joint>

  <link name="lidar_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.000266667" ixy="0" ixz="0" iyy="0.000266667" iyz="0" izz="0.0004"/>
    </inertial>
    <visual>
      <geometry><cylinder radius="0.04" length="0.04"/></geometry>
      <material name="sensor"/>
    </visual>
  </link>
  <joint name="lidar_joint" type="fixed">
    <parent link="base_link"/>
    <child link="lidar_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
  </joint>
</robot>
