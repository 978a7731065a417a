#include "dynamics_kdl.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <kdl/frames.hpp>
#include <kdl/joint.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>
#include <stdexcept>
#include <urdf_parser/urdf_parser.h>
#include <vector>

namespace chessarm::arm::testing {
namespace {

KDL::Frame to_kdl(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  return {KDL::Rotation::Quaternion(x, y, z, w),
          KDL::Vector(p.position.x, p.position.y, p.position.z)};
}

KDL::Frame to_kdl(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d& R = X.linear();
  return {KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1),
                        R(2, 2)),
          KDL::Vector(X.translation().x(), X.translation().y(), X.translation().z())};
}

KDL::Vector to_kdl(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Inertia of a URDF link in its own frame: COM at origin.p, tensor rotated by origin.M.
KDL::RigidBodyInertia to_kdl(const urdf::InertialSharedPtr& in) {
  if (!in) return KDL::RigidBodyInertia::Zero();
  const KDL::Frame origin = to_kdl(in->origin);
  Eigen::Matrix3d I;
  I << in->ixx, in->ixy, in->ixz, in->ixy, in->iyy, in->iyz, in->ixz, in->iyz, in->izz;
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) R(r, c) = origin.M(r, c);
  const Eigen::Matrix3d Il = R * I * R.transpose();
  const KDL::RotationalInertia rot(Il(0, 0), Il(1, 1), Il(2, 2), Il(0, 1), Il(0, 2), Il(1, 2));
  return KDL::RigidBodyInertia(in->mass, origin.p, rot);
}

}  // namespace

KDL::Chain kdl_chain_from_urdf(const std::string& path, const std::string& base,
                               const std::string& tip) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(path);
  if (!model) throw std::runtime_error("kdl_chain_from_urdf: cannot parse " + path);
  std::vector<urdf::LinkConstSharedPtr> links;
  urdf::LinkConstSharedPtr link = model->getLink(tip);
  while (link && link->name != base) {
    links.push_back(link);
    link = link->getParent();
  }
  if (!link) throw std::runtime_error("kdl_chain_from_urdf: " + tip + " is not below " + base);
  std::reverse(links.begin(), links.end());  // base to tip
  KDL::Chain chain;
  for (const urdf::LinkConstSharedPtr& l : links) {
    const urdf::JointSharedPtr& j = l->parent_joint;
    const KDL::Frame F = to_kdl(j->parent_to_joint_origin_transform);
    const KDL::Vector axis = F.M * KDL::Vector(j->axis.x, j->axis.y, j->axis.z);
    KDL::Joint joint(j->name, KDL::Joint::None);
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      joint = KDL::Joint(j->name, F.p, axis, KDL::Joint::RotAxis);
    } else if (j->type == urdf::Joint::PRISMATIC) {
      joint = KDL::Joint(j->name, F.p, axis, KDL::Joint::TransAxis);
    }
    chain.addSegment(KDL::Segment(l->name, joint, F, to_kdl(l->inertial)));
  }
  return chain;
}

KDL::Chain kdl_chain_from_model(const RobotModel& model) {
  KDL::Chain chain;
  const auto& M = model.link_home_poses();
  for (int i = 0; i < model.dof(); ++i) {
    const Eigen::Isometry3d M_prev =
        i == 0 ? Eigen::Isometry3d::Identity() : M[static_cast<std::size_t>(i - 1)];
    const Eigen::Isometry3d X = M_prev.inverse() * M[static_cast<std::size_t>(i)];
    // Joint axis of link i expressed in L_{i-1} at q = 0.
    const Vector6d S = model.screw_axes_space().col(i);
    const Eigen::Vector3d w = M_prev.linear().transpose() * S.head<3>();
    const Eigen::Vector3d v_s = S.tail<3>();
    KDL::Joint joint;
    if (model.joint_types()[static_cast<std::size_t>(i)] == JointType::kRevolute) {
      const Eigen::Vector3d point_R = S.head<3>().cross(v_s);  // a point on the axis, in R
      const Eigen::Vector3d point = M_prev.inverse() * point_R;
      joint = KDL::Joint("j" + std::to_string(i + 1), to_kdl(point), to_kdl(w),
                         KDL::Joint::RotAxis);
    } else {
      const Eigen::Vector3d dir = M_prev.linear().transpose() * v_s;
      joint = KDL::Joint("j" + std::to_string(i + 1), to_kdl(X.translation()), to_kdl(dir),
                         KDL::Joint::TransAxis);
    }
    const LinkInertia& I = model.inertias()[static_cast<std::size_t>(i)];
    const KDL::RotationalInertia rot(I.I_C(0, 0), I.I_C(1, 1), I.I_C(2, 2), I.I_C(0, 1),
                                     I.I_C(0, 2), I.I_C(1, 2));
    chain.addSegment(KDL::Segment("l" + std::to_string(i + 1), joint, to_kdl(X),
                                  KDL::RigidBodyInertia(I.mass, to_kdl(I.p_LC), rot)));
  }
  const Eigen::Isometry3d X_nE =
      M[static_cast<std::size_t>(model.dof() - 1)].inverse() * model.flange_home_pose();
  chain.addSegment(KDL::Segment("flange", KDL::Joint(KDL::Joint::None), to_kdl(X_nE)));
  return chain;
}

}  // namespace chessarm::arm::testing
