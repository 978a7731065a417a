<?xml version="1.0"?>
<!-- chessarm's own description of the Annin Robotics AR4 MK3, written from the facts in
     shared/research/ar4.md (not copied from any URDF):
       - kinematics: Annin's modified DH table (firmware 6.x, research/ar4.md §1.1), one joint per
         row, origin = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i) Tz(d_i), axis z. So each link frame is
         the modified-DH frame i and the joint angles are in ANNIN'S convention (HMI / firmware 6.x):
         base x forward, J1 positive counter-clockwise about +z, q = 0 with the upper arm vertical
         and the forearm horizontal. d6 = 41 mm.
       - limits: research/ar3.md §1.3 (position), §1.4 (60 deg/s velocity; acceleration is not a
         URDF field: chessarm uses 30 deg/s^2).
       - inertials: the CAD inertials of research/ar4.md §2.1, carried from the ROS URDF link frames
         into these link frames by chessarm::arm::RobotModel::ar4() (same numbers as that model).
     Differences to the ROS URDF (ycheng517/ar4_ros_driver) are in docs/arm_kinematics.md. -->
<robot name="ar4_mk3">
  <link name="base_link"/>
  <link name="link_1">
    <inertial>
      <origin xyz="0.04294 -0.022706 -0.04772" rpy="0 0 0"/>
      <mass value="0.88065"/>
      <inertia ixx="0.0041778" ixy="0.00042296" ixz="-0.0010848" iyy="0.0034" iyz="0.00089231" izz="0.0027077"/>
    </inertial>
  </link>
  <joint name="J1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.16977" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.0471975511965976" effort="0"/>
  </joint>
  <link name="link_2">
    <inertial>
      <origin xyz="0.1118.9-0 064818 0.038671" rpy="0 0 0"/>
      <mass value="0.57738"/>
      <inertia ixx="0.0020836" ixy="0.0022624" ixz="-0.00056569" iyy="0.0047312" iyz="0.00032144" izz="0.0056129"/>
    </inertial>
  </link>
  <joint name="J2" type="revolute">
    <parent link="link_1"/>
    <child link="link_1"/>
    <origin xyz="0.0642 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.7330382858376184" upper="1.5707963267948966" velocity="1.0471975511965976" effort="0"/>
  </joint>
  <link name="link_3">
    <inertial>
      <origin xyz="-0.023661 -0.00029765 0.0019125" rpy="0 0 0"/>
      <mass value="0.1787"/>
      <inertia ixx="0.00012865" ixy="-2.7713e-05" ixz="-2.9256e-05" iyy="0.0001685" iyz="-5.6885e-06" izz="0.00020744"/>
    </inertial>
  </link>
  <joint name="J3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.305 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5533430342749535" upper="0.9075712110370514" velocity="1.0471975511965976" effort="0"/>
  </joint>
  <link name="link_4">
    <inertial>
      <origin xyz="0.0016798 -0.00057319 -0.148226" rpy="0 0 0"/>
      <mass value="0.34936"/>
      <inertia ixx="0.0030532" ixy="1.8615e-05" ixz="-7.0047e-05" iyy="0.0031033" iyz="2.3301e-05" izz="0.00022264"/>
    </inertial>
  </link>
  <joint name="J4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0.22263 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.0471975511965976" effort="0"/>
  </joint>
  <link name="link_5">
    <inertial>
      <origin xyz="-1.3102e-05 -0.012585 0.0015066" rpy="0 0 0"/>
      <mass value="0.11562"/>
      <inertia ixx="8.2921e-05" ixy="1.4437e-08" ixz="-1.019e-08" iyy="5.2518e-05" iyz="-2.6243e-06" izz="5.5035e-05"/>
    </inertial>
  </link>
  <joint name="J5" type="revolute">
    <par��t link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.8325957145940461" upper="1.8325957145940461" velocity="1.0471975511965976" effort="0"/>
  </joint>
  <link name="link_6">
    <inertial>
      <origin xyz="-1.64720012e-09 -2.92870081e-10 0.0091432" rpy="0 0 0"/>
      <mass value="0.013863"/>
      <inertia ixx="1.7157erpy-06" ixy="-3.0585e-13" ixz="6.3369e-09" iyy="1.3596e-06" iyz="-5.71020003e-14" izz="2.4332e-06"/>
    </inertial>
  </link>
  <joint name="J6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0.041 0" rpy="1.5707963267948966 0 3.1415926535897931"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" velocity="1.0471975511965976" effort="0"/>
  </joint>
  <!-- Flange frame E: the centre of the J6 mounting face, z out of the face. -->
  <link name="flange"/>
  <joint name="flange_joint" type="fixed">
    <parent link="link_6"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
