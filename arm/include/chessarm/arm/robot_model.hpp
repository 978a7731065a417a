#pragma once
/// The serial-chain robot model shared by kinematics, dynamics and the planner: screw axes, link
/// frames, inertias, limits and the tool frame, built from the AR4 facts, a URDF, a DH table or a
/// product-of-exponentials description.
///
/// Notation (Lynch & Park, "Modern Robotics", 2017, ch. 4): a screw axis is a 6-vector
/// S = (omega, v), angular part first. For a revolute joint omega is the unit axis direction and
/// v = -omega x p for any point p on the axis; for a prismatic joint omega = 0 and v is the unit
/// direction of motion. Frames: R robot base, E flange (J6 face), G tool centre point (TCP),
/// L_i the link frame of link i (the body moved by joint i). Units: m, rad, kg.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/arm/trajectory.hpp"

namespace chessarm::arm {

/// Largest number of joints any model may have (fixed-capacity scratch in the solvers).
inline constexpr int kMaxDof = 12;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6Xd = Eigen::Matrix<double, 6, Eigen::Dynamic>;

enum class JointType { kRevolute, kPrismatic };

/// Rigid-body inertia of one link.
struct LinkInertia {
  double mass = 0.0;                                 ///< [kg], >= 0
  Eigen::Vector3d p_LC = Eigen::Vector3d::Zero();    ///< centre of mass in link frame L [m]
  Eigen::Matrix3d I_C = Eigen::Matrix3d::Zero();     ///< inertia about the COM, axes of L [kg m^2]
};

/// One row of a Denavit–Hartenberg table. The joint variable q_i adds to `theta` (revolute) or
/// to `d` (prismatic). Standard DH (Denavit & Hartenberg 1955; Spong et al.):
///   X_{i-1,i} = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).
/// Modified DH (Craig, "Introduction to Robotics", 3rd ed., §3.4):
///   X_{i-1,i} = Rx(alpha_{i-1}) Tx(a_{i-1}) Rz(theta_i + q_i) Tz(d_i),
/// where row i holds (alpha_{i-1}, a_{i-1}, theta_i, d_i).
struct DhRow {
  double theta_rad = 0.0;  ///< joint-angle offset [rad]
  double alpha_rad = 0.0;  ///< link twist [rad]
  double d_m = 0.0;        ///< link offset [m]
  double a_m = 0.0;        ///< link length [m]
  JointType type = JointType::kRevolute;
};

enum class DhConvention { kStandard, kModified };

/// A DH description as stored in a model built from one (used by `fk_dh`).
struct DhTable {
  std::vector<DhRow> rows;
  DhConvention convention = DhConvention::kStandard;
  /// Flange frame E relative to the last DH frame (identity for the AR4 tables).
  Eigen::Isometry3d X_NE = Eigen::Isometry3d::Identity();
};

/// OPW (ortho-parallel basis + spherical wrist) parameters of Brandstötter, Angerer & Hofbaur,
/// "An analytical solution of the inverse kinematics problem of industrial serial manipulators
/// with an ortho-parallel basis and a spherical wrist", Austrian Robotics Workshop 2014.
/// Lengths [m]. The OPW joint angle is theta_i = sign_i * q_i - offset_i, and the OPW zero pose is
/// the arm pointing straight up with the flange z axis along base +z. `X_RO` is the OPW base in
/// the model base R and `X_FE` the model flange E in the OPW flange frame F.
struct OpwParameters {
  double a1 = 0, a2 = 0, b = 0, c1 = 0, c2 = 0, c3 = 0, c4 = 0;
  Eigen::Matrix<double, 6, 1> sign = Eigen::Matrix<double, 6, 1>::Ones();
  Eigen::Matrix<double, 6, 1> offset_rad = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Isometry3d X_RO = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_FE = Eigen::Isometry3d::Identity();
};

enum class Ar4Variant { kMk1, kMk2, kMk3 };

/// Options of the URDF loader.
struct UrdfOptions {
  std::string base_link;  ///< chain start; empty = the URDF root link
  std::string tip_link;   ///< flange frame E; empty = the single leaf of the movable chain
  /// Used for a joint whose <limit velocity> is missing or 0 [rad/s] (60 deg/s).
  double default_velocity_rad_s = 1.0471975511965976;
  /// URDF has no acceleration limit; this is used for every joint [rad/s^2] (30 deg/s^2).
  double default_acceleration_rad_s2 = 0.5235987755982988;
};

/// A serial chain of n revolute/prismatic joints fixed to base frame R.
///
/// Link frame L_i is the frame the source description attaches to link i (URDF: the child link
/// frame of joint i; DH: DH frame i; PoE: the frame given with the screw axis, or at the joint
/// when none is given). Its home pose M_i = X_RL_i(q = 0). The chain at configuration q is
///   X_RL_i(q) = exp([S_1] q_1) ... exp([S_i] q_i) M_i,   X_RE(q) = exp([S_1] q_1) ... M.
/// Immutable after construction except for the tool frame, limits and inertias (setters
/// validate). Thread-safe for concurrent const use.
class RobotModel {
 public:
  /// The project's AR4 description in Annin's joint convention (HMI / firmware 6.x and Annin's
  /// DH sheet: base x forward, z up, J1 positive counter-clockwise about +z; q = 0 is the arm
  /// with the upper arm vertical and the forearm horizontal forward). Sources: research/ar4.md
  /// §1.1 (DH), §1.3 (limits), §1.4 (60 deg/s, 30 deg/s^2), §2.1 (inertias, mapped into our
  /// link frames), §4 (gripper TCP 64.2 mm in front of the flange). MK1/MK2 differ from MK3 only
  /// in d6 (36.25 mm vs 41 mm) and the J4/J6 limits (+-165/+-155 deg vs +-180/+-180 deg).
  static RobotModel ar4(Ar4Variant variant);

  /// Loads the chain from base to tip of a URDF file. Fixed joints are folded into the next
  /// movable joint (or into the flange); inertias of links attached by fixed joints are merged.
  /// @throws std::invalid_argument naming the file and the offending link/joint/element.
  static RobotModel from_urdf(const std::string& path, const UrdfOptions& options = {});
  /// Same from URDF text; `source_name` is used in messages.
  static RobotModel from_urdf_string(const std::string& xml, const UrdfOptions& options = {},
                                     const std::string& source_name = "<string>");

  /// Builds a model from a DH table. Link frame i = DH frame i. `limits` must have size n.
  /// @throws std::invalid_argument naming the row ("dh row 3: alpha_rad = nan: must be finite").
  static RobotModel from_dh(const DhTable& table, const JointLimits& limits,
                            std::vector<std::string> joint_names = {});

  /// Builds a model from space screw axes (columns of Slist, in R at q = 0) and the flange home
  /// pose M = X_RE(0). Without `link_home_poses` the link frame i is placed on joint axis i
  /// (closest point to the base origin) with the orientation of R.
  /// @throws std::invalid_argument naming the column ("Slist column 2: |omega| = 0.5: ...").
  static RobotModel from_poe(const Matrix6Xd& Slist, const Eigen::Isometry3d& M,
                             const JointLimits& limits, std::vector<std::string> joint_names = {},
                             std::vector<Eigen::Isometry3d> link_home_poses = {});

  int dof() const { return static_cast<int>(S_.cols()); }
  const std::string& name() const { return name_; }
  const std::vector<std::string>& joint_names() const { return joint_names_; }
  const std::vector<JointType>& joint_types() const { return types_; }

  /// Space screw axes S_i (columns), expressed in R at q = 0.
  const Matrix6Xd& screw_axes_space() const { return S_; }
  /// Body screw axes B_i = Ad(M^-1) S_i, expressed in E at q = 0.
  const Matrix6Xd& screw_axes_body() const { return B_; }
  /// Joint axis i expressed in its own link frame: A_i = Ad(M_i^-1) S_i (used by recursive
  /// dynamics: X_{L_{i-1} L_i}(q) = (M_{i-1}^-1 M_i) exp([A_i] q_i)).
  const Matrix6Xd& screw_axes_link() const { return A_; }
  /// Home poses M_i = X_RL_i(0), i = 0..n-1 for links 1..n.
  const std::vector<Eigen::Isometry3d>& link_home_poses() const { return M_links_; }
  /// Constant parent-to-child offsets T_i = M_{i-1}^-1 M_i (T_1 = M_1), so that
  /// X_RL_i(q) = X_RL_{i-1}(q) T_i exp([A_i] q_i).
  const std::vector<Eigen::Isometry3d>& link_parent_offsets() const { return T_parent_; }
  /// Flange in the last link frame, M_n^-1 M (constant).
  const Eigen::Isometry3d& flange_in_last_link() const { return T_flange_; }
  /// Flange home pose M = X_RE(0).
  const Eigen::Isometry3d& flange_home_pose() const { return M_; }
  /// Tool frame G in the flange frame E (the TCP), identity unless set.
  const Eigen::Isometry3d& X_EG() const { return X_EG_; }
  const std::vector<LinkInertia>& inertias() const { return inertias_; }
  const JointLimits& limits() const { return limits_; }
  /// The DH table this model was built from (or an equivalent one for `ar4`), if any.
  const std::optional<DhTable>& dh() const { return dh_; }
  /// OPW parameters when the model is known to have that structure (the AR4), for `ik_analytic`.
  const std::optional<OpwParameters>& opw() const { return opw_; }

  /// @throws std::invalid_argument if X_EG is not a rigid transform (rotation part orthonormal).
  void set_tool(const Eigen::Isometry3d& X_EG);
  /// @throws std::invalid_argument naming the joint and the rule (size, lower <= upper, > 0).
  void set_limits(const JointLimits& limits);
  /// @throws std::invalid_argument for a negative mass, a non-symmetric or non-PSD inertia or
  /// one violating the triangle inequality.
  void set_inertia(int link, const LinkInertia& inertia);
  /// Attaches OPW parameters after checking that they reproduce this model's flange pose on a
  /// fixed set of configurations to 1e-9 m / 1e-9 rad.
  /// @throws std::invalid_argument saying at which configuration they disagree and by how much.
  void set_opw(const OpwParameters& opw);
  void set_name(std::string name) { name_ = std::move(name); }

 private:
  RobotModel() = default;
  /// Validates everything and derives B_, A_. `what` prefixes messages.
  void finish(const std::string& what);

  std::string name_;
  std::vector<std::string> joint_names_;
  std::vector<JointType> types_;
  Matrix6Xd S_, B_, A_;
  std::vector<Eigen::Isometry3d> M_links_;
  std::vector<Eigen::Isometry3d> T_parent_;
  Eigen::Isometry3d T_flange_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d M_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_EG_ = Eigen::Isometry3d::Identity();
  std::vector<LinkInertia> inertias_;
  JointLimits limits_;
  std::optional<DhTable> dh_;
  std::optional<OpwParameters> opw_;
};

/// Default AR4 joint limits of a variant (research/ar4.md §1.3, §1.4), radians.
JointLimits ar4_limits(Ar4Variant variant);
/// The AR4 standard DH table of Annin's kinematics sheet (research/ar4.md §1.1).
DhTable ar4_dh_standard(Ar4Variant variant);
/// The AR4 modified DH table of Annin's firmware 6.x / 1.x–3.x (research/ar4.md §1.1).
DhTable ar4_dh_modified(Ar4Variant variant);
/// OPW parameters of the AR4 in Annin's convention (research/ar4.md §1.6, first rows).
OpwParameters ar4_opw(Ar4Variant variant);
/// Default AR4 servo-gripper TCP in the flange frame: 64.2 mm along +z_E, the fingertip centre
/// of Annin's SG1 gripper (research/ar4.md §4). Jaws travel along +-y_E.
Eigen::Isometry3d ar4_default_tool();
/// The base frame of the ROS URDF (ycheng517/ar4_ros_driver `base_link`) in our AR4 base R:
/// a +90 deg yaw about z (research/ar4.md §1.2; docs/arm_kinematics.md).
Eigen::Isometry3d ar4_ros_base_in_annin_base();
/// The ROS URDF link frames link_1..link_6 at q = 0 expressed in our base R (7 mm joint_3 offset
/// removed, literals read as exact pi/2, pi). Used to map the URDF's inertials and in tests.
std::vector<Eigen::Isometry3d> ar4_ros_link_frames_at_zero(Ar4Variant variant);
/// Parses "ar4-mk1" | "ar4-mk2" | "ar4-mk3". @throws std::invalid_argument listing the choices.
Ar4Variant parse_ar4_variant(const std::string& text);

}  // namespace chessarm::arm
