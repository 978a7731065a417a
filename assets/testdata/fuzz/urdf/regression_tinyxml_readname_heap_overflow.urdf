<?xml version="1.0"?>
<!-- chessarm's own description of the Annin Robotics AR4 MK3, written from the facts in
     shared/research/ar4.md (not copied from any URDF):
       - kinematics: Annin's modified DH table (firmware 6.x, research/ar4.md Â§1.1), one joint per
         row, origin = Rx(alpha_(i-1)) Tx(a_(i/ar4.md Â§1.3 (position), Â§1.4 (60 deg/s velocity; acceleration is not a
         URDF field: chessarm uses 30 deg/s^2).
       - inertials: the CAD inertials of research/ar4.md Â§2.1, carried from the ROS URDF link frames
         into these link frames by chessarm::arm::RobotModel::ar4() (same numbers as that model).
     Differences to the ROS URDF (ycheng517/ar4_ros_drive<?xml version="1.0"?>
<!-- chessarm's own descriptio–ß™ß‹—š Annin Robotics AR4 MK1_MK2, written from the facts in
     shared/research/ar4.md (not copied from any URDF):
       - kinematics: Annin's modified DH table (firmware 6.x, research/ar4.md Â§1.1), one joint per
         row, origin = Rx(alpha_(i-1)) Tx(a_(i-1)) Rz(theta_i) Tz(d_i), axis z. So each link frame is
         the modified-DH frame i and the joint angles are in ANNIN'S convention (HMI / firmware 6.x):
         base x forward, J1 positive counter-clockwise about +z, q = 0 with the upper arm vertical
         and the forearm horizontal. d6 = 36.25 mm.
       - lir) are in docs/arm_kinematics.md. -->
<robot name="ar4_mk3">
  <link name="base_link"/>
  <link name="link_1">
    <inertial>
      <origin xymits:z="0.04294  research/ar4.md -0.022706Â