// RobotModel from a URDF (ROS URDF XML, http://wiki.ros.org/urdf/XML) through urdfdom.
#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "chessarm/arm/robot_model.hpp"

namespace chessarm::arm {
namespace {

[[noreturn]] void bad(const std::string& m) { throw std::invalid_argument(m); }

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// Collects urdfdom's console_bridge messages while parsing, so the exception can carry them.
class CaptureHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

Eigen::Isometry3d to_iso(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

bool movable(const urdf::Joint& j) {
  return (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS ||
          j.type == urdf::Joint::PRISMATIC) &&
         !j.mimic;
}

bool subtree_has_movable(const urdf::Link& link) {
  for (const auto& j : link.child_joints)
    if (movable(*j)) return true;
  for (const auto& c : link.child_links)
    if (subtree_has_movable(*c)) return true;
  return false;
}

// Adds inertia `add` (expressed in frame L) to `acc` (expressed in L): combined mass, COM and
// inertia about the new COM (parallel-axis theorem).
void merge_inertia(LinkInertia& acc, const LinkInertia& add) {
  const double m = acc.mass + add.mass;
  if (m <= 0) return;
  const Eigen::Vector3d c = (acc.mass * acc.p_LC + add.mass * add.p_LC) / m;
  auto shift = [](const LinkInertia& li, const Eigen::Vector3d& to) {
    const Eigen::Vector3d d = li.p_LC - to;
    return Eigen::Matrix3d(li.I_C + li.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  acc.I_C = shift(acc, c) + shift(add, c);
  acc.mass = m;
  acc.p_LC = c;
}

LinkInertia link_inertia(const urdf::Link& link, const std::string& src) {
  LinkInertia li;
  if (!link.inertial) return li;
  const urdf::Inertial& in = *link.inertial;
  if (!std::isfinite(in.mass) || in.mass < 0)
    bad(src + ": link '" + link.name + "': inertial mass = " + num(in.mass) + ": must be >= 0");
  const Eigen::Isometry3d X = to_iso(in.origin);
  Eigen::Matrix3d I;
  I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  li.mass = in.mass;
  li.p_LC = X.translation();
  li.I_C = X.linear() * I * X.linear().transpose();
  return li;
}

LinkInertia transformed(const LinkInertia& li, const Eigen::Isometry3d& X_AB) {
  LinkInertia out;
  out.mass = li.mass;
  out.p_LC = X_AB * li.p_LC;
  out.I_C = X_AB.linear() * li.I_C * X_AB.linear().transpose();
  return out;
}

}  // namespace

RobotModel RobotModel::from_urdf(const std::string& path, const UrdfOptions& options) {
  std::ifstream f(path);
  if (!f) bad("URDF '" + path + "': cannot open the file");
  std::stringstream ss;
  ss << f.rdbuf();
  return from_urdf_string(ss.str(), options, path);
}

namespace {
// urdfdom links a child link into its parent's child_links (shared_ptr) before it validates the
// tree, so a joint whose child is its own parent, a link with two parent joints or a parent
// cycle leaks the whole model (found by fuzz/fuzz_urdf.cpp; regression inputs in
// assets/testdata/fuzz/urdf/). Rejects those graphs before urdfdom sees them.
void check_joint_graph(const std::string& xml, const std::string& src) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error()) return;  // urdfdom reports the XML error
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child -> (parent, joint)
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const TiXmlElement* pe = j->FirstChildElement("parent");
    const TiXmlElement* ce = j->FirstChildElement("child");
    const char* pl = pe ? pe->Attribute("link") : nullptr;
    const char* cl = ce ? ce->Attribute("link") : nullptr;
    if (!pl || !cl) continue;  // urdfdom reports the missing element
    const char* jn = j->Attribute("name");
    const std::string joint = jn ? jn : "";
    if (std::string(pl) == cl) bad(src + ": joint '" + joint + "': parent and child are the same link '" + cl + "'");
    auto [it, inserted] = parent_of.emplace(cl, std::make_pair(std::string(pl), joint));
    if (!inserted)
      bad(src + ": link '" + cl + "' is the child of two joints ('" + it->second.second + "' and '" + joint +
          "'); a URDF must be a tree");
  }
  for (const auto& [start, unused] : parent_of) {
    std::string link = start;
    for (size_t steps = 0; steps <= parent_of.size(); ++steps) {
      auto it = parent_of.find(link);
      if (it == parent_of.end()) break;
      link = it->second.first;
      if (link == start) bad(src + ": link '" + start + "' is its own ancestor (joint cycle); a URDF must be a tree");
    }
  }
}
}  // namespace

RobotModel RobotModel::from_urdf_string(const std::string& xml, const UrdfOptions& options,
                                        const std::string& source_name) {
  const std::string src = "URDF '" + source_name + "'";
  if (!(options.default_velocity_rad_s > 0) || !(options.default_acceleration_rad_s2 > 0))
    bad(src + ": UrdfOptions default_velocity_rad_s and default_acceleration_rad_s2 must be > 0");
  check_joint_graph(xml, src);
  CaptureHandler capture;
  console_bridge::OutputHandler* previous = console_bridge::getOutputHandler();
  console_bridge::useOutputHandler(&capture);
  urdf::ModelInterfaceSharedPtr model;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    console_bridge::useOutputHandler(previous);
    bad(src + ": " + e.what());
  }
  console_bridge::useOutputHandler(previous);
  if (!model) bad(src + ": not a valid URDF" + (capture.text().empty() ? "" : ": " + capture.text()));

  urdf::LinkConstSharedPtr base = options.base_link.empty() ? model->getRoot() : model->getLink(options.base_link);
  if (!base) bad(src + ": base_link '" + options.base_link + "' is not a link of the URDF");

  // The joints from base to tip.
  std::vector<urdf::JointConstSharedPtr> chain;
  if (!options.tip_link.empty()) {
    urdf::LinkConstSharedPtr tip = model->getLink(options.tip_link);
    if (!tip) bad(src + ": tip_link '" + options.tip_link + "' is not a link of the URDF");
    for (urdf::LinkConstSharedPtr l = tip; l != base; l = l->getParent()) {
      if (!l->getParent())
        bad(src + ": tip_link '" + options.tip_link + "' is not below base_link '" + base->name + "'");
      chain.insert(chain.begin(), l->parent_joint);
    }
  } else {
    urdf::LinkConstSharedPtr cur = base;
    while (true) {
      std::vector<urdf::JointConstSharedPtr> next;
      std::vector<urdf::JointConstSharedPtr> fixed_leaves;
      for (const auto& j : cur->child_joints) {
        const urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
        if (movable(*j) || (child && subtree_has_movable(*child)))
          next.push_back(j);
        else
          fixed_leaves.push_back(j);
      }
      if (next.size() > 1) {
        std::string names;
        for (const auto& j : next) names += (names.empty() ? "'" : ", '") + j->child_link_name + "'";
        bad(src + ": link '" + cur->name + "' branches into " + names + ": set tip_link to choose the chain");
      }
      if (next.empty()) {
        if (fixed_leaves.size() == 1) {
          chain.push_back(fixed_leaves.front());
          cur = model->getLink(fixed_leaves.front()->child_link_name);
          continue;
        }
        break;
      }
      chain.push_back(next.front());
      cur = model->getLink(next.front()->child_link_name);
    }
  }

  RobotModel m;
  m.name_ = model->getName();
  std::vector<double> lower, upper, velocity;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();  // current link frame in base, q = 0
  Eigen::Isometry3d X_last = Eigen::Isometry3d::Identity();  // last movable link frame
  std::vector<Vector6d> screws;
  for (const auto& j : chain) {
    const std::string jn = src + ": joint '" + j->name + "'";
    const Eigen::Isometry3d origin = to_iso(j->parent_to_joint_origin_transform);
    if (!origin.matrix().allFinite()) bad(jn + ": origin has non-finite values");
    X = X * origin;
    const urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
    switch (j->type) {
      case urdf::Joint::FIXED:
        if (!m.M_links_.empty())
          merge_inertia(m.inertias_.back(), transformed(link_inertia(*child, src), X_last.inverse() * X));
        continue;
      case urdf::Joint::FLOATING:
      case urdf::Joint::PLANAR:
        bad(jn + ": type floating/planar is not supported in a serial arm");
      case urdf::Joint::UNKNOWN:
        bad(jn + ": unknown joint type");
      default:
        break;
    }
    if (j->mimic) bad(jn + ": mimic joints on the chain are not supported");
    Eigen::Vector3d a(j->axis.x, j->axis.y, j->axis.z);
    if (!a.allFinite() || a.norm() < 1e-9) bad(jn + ": axis (" + num(a.x()) + " " + num(a.y()) + " " + num(a.z()) + ") has zero length");
    a.normalize();
    const Eigen::Vector3d w = X.linear() * a;
    Vector6d S;
    if (j->type == urdf::Joint::PRISMATIC) {
      S << Eigen::Vector3d::Zero(), w;
      m.types_.push_back(JointType::kPrismatic);
    } else {
      S << w, -w.cross(X.translation());
      m.types_.push_back(JointType::kRevolute);
    }
    screws.push_back(S);
    m.joint_names_.push_back(j->name);
    m.M_links_.push_back(X);
    m.inertias_.push_back(link_inertia(*child, src));
    X_last = X;
    if (j->type == urdf::Joint::CONTINUOUS) {
      lower.push_back(-INFINITY);
      upper.push_back(INFINITY);
    } else {
      if (!j->limits) bad(jn + ": has no <limit> element (required for revolute and prismatic joints)");
      if (!(j->limits->lower <= j->limits->upper))
        bad(jn + ": limit lower = " + num(j->limits->lower) + " > upper = " + num(j->limits->upper));
      lower.push_back(j->limits->lower);
      upper.push_back(j->limits->upper);
    }
    double v = j->limits ? j->limits->velocity : 0.0;
    if (!std::isfinite(v) || v < 0) bad(jn + ": limit velocity = " + num(v) + ": must be >= 0");
    velocity.push_back(v > 0 ? v : options.default_velocity_rad_s);
  }
  if (screws.empty()) bad(src + ": no movable joint between '" + base->name + "' and the tip");
  const int n = static_cast<int>(screws.size());
  m.S_.resize(6, n);
  for (int i = 0; i < n; ++i) m.S_.col(i) = screws[static_cast<size_t>(i)];
  m.M_ = X;
  m.limits_.lower = Eigen::Map<Eigen::VectorXd>(lower.data(), n);
  m.limits_.upper = Eigen::Map<Eigen::VectorXd>(upper.data(), n);
  m.limits_.velocity = Eigen::Map<Eigen::VectorXd>(velocity.data(), n);
  m.limits_.acceleration = Eigen::VectorXd::Constant(n, options.default_acceleration_rad_s2);
  m.finish(src);
  return m;
}

}  // namespace chessarm::arm
