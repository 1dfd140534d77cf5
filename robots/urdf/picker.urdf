<?xml version="1.0"?>
<!-- picker: a differential-drive robot of radius 0.4 m and height 1.2 m.
     Frame origin on the floor under the centre, x forward, y left. The body cylinder is the
     footprint disc, 0.01 m above the floor. Two wheels (radius 0.08 m, track 0.6 m) carry
     it; frictionless front and rear ball casters 2 mm clear of the floor stop it tipping.
     The lidar sits 0.3 m up. -->
<robot name="picker">
  <material name="body"><color rgba="0.85 0.55 0.15 1"/></material>
  <material name="rubber"><color rgba="0.1 0.1 0.1 1"/></material>
  <material name="sensor"><color rgba="0.9 0.1 0.1 1"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.61" rpy="0 0 0"/>
      <mass value="60"/>
      <inertia ixx="9.6" ixy="0" ixz="0" iyy="9.6" iyz="0" izz="4.8"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.61" rpy="0 0 0"/>
      <geometry><cylinder radius="0.4" length="1.2"/></geometry>
      <material name="body"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.61" rpy="0 0 0"/>
      <geometry><cylinder radius="0.4" length="1.2"/></geometry>
    </collision>
  </link>

  <link name="left_wheel">
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00346667" ixy="0" ixz="0" iyy="0.0064" iyz="0" izz="0.00346667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="left_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="left_wheel"/>
    <origin xyz="0 0.3 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="100"/>
  </joint>

  <link name="right_wheel">
    <contact>
      <lateral_friction value="1.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.00346667" ixy="0" ixz="0" iyy="0.0064" iyz="0" izz="0.00346667"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.08" length="0.04"/></geometry>
    </collision>
  </link>
  <joint name="right_wheel_joint" type="continuous">
    <parent link="base_link"/>
    <child link="right_wheel"/>
    <origin xyz="0 -0.3 0.08" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="8" velocity="100"/>
  </joint>

  <link name="front_caster">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000256" ixy="0" ixz="0" iyy="0.000256" iyz="0" izz="0.000256"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="front_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="front_caster"/>
    <origin xyz="0.3 0 0.042" rpy="0 0 0"/>
  </joint>

  <link name="rear_caster">
    <contact>
      <lateral_friction value="0.0"/>
      <rolling_friction value="0.0"/>
      <spinning_friction value="0.0"/>
    </contact>
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000256" ixy="0" ixz="0" iyy="0.000256" iyz="0" izz="0.000256"/>
    </inertial>
    <visual>
      <geometry><sphere radius="0.04"/></geometry>
      <material name="rubber"/>
    </visual>
    <collision>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="rear_caster_joint" type="fixed">
    <parent link="base_link"/>
    <child link="rear_caster"/>
    <origin xyz="-0.3 0 0.042" rpy="0 0 0"/>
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
