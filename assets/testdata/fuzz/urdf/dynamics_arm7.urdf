<?xml version="1.0"?>
<!-- A made-up 7-joint serial arm (6 revolute + 1 prismatic) for the dynamics tests: not the
     AR4. It exercises what the AR4 does not: axes along x, y, z and off-axis directions, joint
     origins with rpy, a prismatic joint, fixed joints inside the chain and at the tip,
     off-axis centres of mass, products of inertia and an inertial frame with rpy.
     Written for chessarm's tests (tests/arm/dynamics_*), values chosen to be physically
     plausible (masses 0.2-2.5 kg, inertias satisfying the triangle inequality). -->
<robot name="dyn_arm7">
  <link name="world_base"/>
  <joint name="mount" type="fixed">
    <parent link="world_base"/>
    <child link="base"/>
    <origin xyz="0.02 -0.01 0.05" rpy="0 0 0.3"/>
  </joint>
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.03"/>
      <mass value="3.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.012"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="50" velocity="2.0"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.01 0.005 0.06"/>
      <mass value="2.5"/>
      <inertia ixx="0.012" ixy="0.0004" ixz="-0.0003" iyy="0.011" iyz="0.0002" izz="0.006"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.03 0 0.1" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" effort="50" velocity="2.0"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.15 0.01 -0.02" rpy="0.1 -0.2 0.3"/>
      <mass value="2.0"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="0.0001" iyy="0.03" iyz="-0.0001" izz="0.031"/>
    </inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="30" velocity="2.5"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0.05 -0.01 0.02"/>
      <mass value="1.2"/>
      <inertia ixx="0.002" ixy="-0.0001" ixz="0.0002" iyy="0.006" iyz="0.0001" izz="0.0055"/>
    </inertial>
  </link>
  <joint name="elbow_plate" type="fixed">
    <parent link="l3"/>
    <child link="l3b"/>
    <origin xyz="0.1 0.0 0.01" rpy="0 0.2 0"/>
  </joint>
  <link name="l3b">
    <inertial>
      <origin xyz="0.02 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="j4" type="prismatic">
    <parent link="l3b"/>
    <child link="l4"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="0.8 0 0.6"/>
    <limit lower="0.0" upper="0.15" effort="100" velocity="0.3"/>
  </joint>
  <link name="l4">
    <inertial>
      <origin xyz="0.04 0.002 0.001"/>
      <mass value="0.8"/>
      <inertia ixx="0.0008" ixy="0.00002" ixz="0" iyy="0.0015" iyz="0" izz="0.0014"/>
    </inertial>
  </link>
  <joint name="j5" type="revolute">
    <parent link="l4"/>
    <child link="l5"/>
    <origin xyz="0.08 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="3.0" effort="10" velocity="3.0"/>
  </joint>
  <link name="l5">
    <inertial>
      <origin xyz="0 0.003 0.03"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0.00001" iyy="0.0004" iyz="0" izz="0.0002"/>
    </inertial>
  </link>
  <joint name="j6" type="revolute">
    <parent link="l5"/>
    <child link="l6"/>
    <origin xyz="0 0 0.06" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-2.0" upper="2.0" effort="10" velocity="3.0"/>
  </joint>
  <link name="l6">
    <inertial>
      <origin xyz="0.01 0.02 0.005"/>
      <mass value="0.3"/>
      <inertia ixx="0.00015" ixy="0.00001" ixz="0" iyy="0.0001" iyz="0.00001" izz="0.00012"/>
    </inertial>
  </link>
  <joint name="j7" type="revolute">
    <parent link="l6"/>
    <child link="l7"/>
    <origin xyz="0 0.04 0" rpy="0.2 0.1 -0.3"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-3.0" upper="3.0" effort="5" velocity="4.0"/>
  </joint>
  <link name="l7">
    <inertial>
      <origin xyz="0.002 0.02 0.03"/>
      <mass value="0.2"/>
      <inertia ixx="0.00008" ixy="0" ixz="0.000005" iyy="0.00009" iyz="0" izz="0.00005"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="l7"/>
    <child link="flange"/>
    <origin xyz="0.01 0.05 0.02" rpy="0 0 0.5"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="0.1"/>
      <inertia ixx="0.00002" ixy="0" ixz="0" iyy="0.00002" iyz="0" izz="0.00003"/>
    </inertial>
  </link>
</robot>
