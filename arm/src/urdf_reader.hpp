#pragma once
// The project's URDF reader (internal to the arm module; tests include it to cross-check it
// against urdfdom). Reads ROS URDF XML (http://wiki.ros.org/urdf/XML) with tinyxml2 and keeps
// exactly what RobotModel needs: the robot name, links with their <inertial>, joints with type,
// parent, child, <origin>, <axis>, <limit> and <mimic>. Visual, collision, material,
// transmission, gazebo and the other joint elements are skipped unread. Everything it keeps is
// validated: a missing attribute, a bad number, an unknown joint type, a duplicate name or
// element, an undefined link, a joint graph that is not one tree (self-parent, two parents, a
// cycle, two roots) is an std::invalid_argument naming the line and the element.
//
// Why not urdfdom: Debian's urdfdom 3.0.1 parses with tinyxml 2.6.2, whose TiXmlBase::ReadName
// reads past its buffer on a malformed attribute (fuzz/fuzz_urdf.cpp, docs/fuzzing.md), and it
// leaked whole models on non-tree graphs. tinyxml2 (9.0.0) is maintained and bounds its element
// depth (TINYXML2_MAX_ELEMENT_DEPTH).
//
// Units as in URDF: m, rad, kg, kg m^2, N or N m (effort), rad/s or m/s (velocity).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace chessarm::arm::urdf_xml {

/// An <origin xyz="..." rpy="..."/>: the child frame in the parent frame. rpy are fixed-axis
/// roll, pitch, yaw (URDF spec: R = Rz(yaw) Ry(pitch) Rx(roll)).
struct Pose {
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  ///< [m]
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  ///< [rad]
  /// X_parent_child as a rigid transform.
  Eigen::Isometry3d transform() const;
};

/// A link's <inertial>: mass and inertia about the centre of mass C, axes of frame C.
struct Inertial {
  Pose origin;      ///< C in the link frame L
  double mass = 0;  ///< [kg], >= 0
  double ixx = 0, ixy = 0, ixz = 0, iyy = 0, iyz = 0, izz = 0;  ///< [kg m^2]
};

struct Link {
  std::string name;
  int line = 0;  ///< line of <link> in the text
  std::optional<Inertial> inertial;
  int parent_joint = -1;          ///< index into Robot::joints, -1 for the root
  std::vector<int> child_joints;  ///< indices into Robot::joints, sorted by joint name
};

enum class JointType { kRevolute, kContinuous, kPrismatic, kFixed, kFloating, kPlanar };

/// A joint's <limit>. lower/upper default to 0 (URDF spec); effort and velocity are required.
struct Limit {
  double lower = 0, upper = 0;  ///< [rad] or [m]
  double effort = 0;            ///< [N m] or [N]
  double velocity = 0;          ///< [rad/s] or [m/s]
};

/// A joint's <mimic>: q = multiplier * q_joint + offset.
struct Mimic {
  std::string joint;
  double multiplier = 1, offset = 0;
};

struct Joint {
  std::string name;
  int line = 0;  ///< line of <joint> in the text
  JointType type = JointType::kFixed;
  std::string parent, child;          ///< link names
  int parent_link = -1, child_link = -1;  ///< indices into Robot::links
  Pose origin;                        ///< child link frame in the parent link frame at q = 0
  /// Joint axis in the child link frame (not normalised); (1, 0, 0) when <axis> is absent.
  /// Not read for fixed and floating joints (URDF spec).
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  std::optional<Limit> limit;
  std::optional<Mimic> mimic;
};

/// A validated URDF: links and joints in document order, one tree.
struct Robot {
  std::string name;
  std::vector<Link> links;
  std::vector<Joint> joints;
  int root = -1;  ///< index of the root link (the only link without a parent joint)
  std::map<std::string, int, std::less<>> link_index, joint_index;

  /// Index of the link/joint called `name`, -1 if there is none.
  int find_link(std::string_view name) const;
  int find_joint(std::string_view name) const;
};

/// The URDF keyword of a joint type ("revolute", ...).
const char* type_name(JointType t);

/// Parses and validates URDF text. `src` prefixes every message (e.g. "URDF 'arm.urdf'").
/// @throws std::invalid_argument "<src>: line N: joint 'j2': <limit> has no 'velocity'
///         attribute", "<src>: not a valid URDF: <XML error>", ...
Robot read(std::string_view xml, const std::string& src);

}  // namespace chessarm::arm::urdf_xml
