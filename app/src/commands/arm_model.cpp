// chessarm arm fk | ik | jacobian: the robot model's kinematics on the command line.
// Degrees and millimetres on the command line and in the human output; with --json every
// quantity is SI (rad, m) and poses are 4x4 homogeneous matrices (row-major) in the base frame R.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "chessarm/arm/kinematics.hpp"
#include "cli/args.hpp"
#include "commands/commands.hpp"

namespace chessarm::app {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void add_robot_options(cli::ArgParser& p) {
  p.option("robot", "NAME", "ar4-mk1 | ar4-mk2 | ar4-mk3", "ar4-mk3")
      .option("urdf", "FILE", "load the robot from a URDF instead of --robot")
      .option("tip", "LINK", "URDF flange link (default: the chain's single leaf)")
      .list("tool", "X Y Z", "TCP in the flange frame E [mm] (default: the AR4 gripper, 0 0 64.2; "
                             "URDF: 0 0 0)");
}

arm::RobotModel load_robot(const cli::ArgParser& p) {
  arm::RobotModel model = [&] {
    if (p.has("urdf")) {
      arm::UrdfOptions o;
      o.tip_link = p.get_or("tip", "");
      return arm::RobotModel::from_urdf(*p.get("urdf"), o);
    }
    if (p.has("tip")) throw cli::UsageError("--tip needs --urdf");
    return arm::RobotModel::ar4(arm::parse_ar4_variant(*p.get("robot")));
  }();
  if (p.has("tool")) {
    const auto words = p.get_all("tool");
    if (words.size() != 3) throw cli::UsageError("--tool needs 3 values (X Y Z mm), got " + std::to_string(words.size()));
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    for (int i = 0; i < 3; ++i) {
      std::size_t used = 0;
      double v = 0;
      try {
        v = std::stod(words[static_cast<size_t>(i)], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != words[static_cast<size_t>(i)].size() || !std::isfinite(v))
        throw cli::UsageError("--tool value '" + words[static_cast<size_t>(i)] + "' is not a number");
      X.translation()[i] = v * 1e-3;
    }
    model.set_tool(X);
  }
  return model;
}

std::vector<double> parse_numbers(const cli::ArgParser& p, const std::string& name, size_t count,
                                  const std::string& what) {
  const auto words = p.get_all(name);
  if (words.size() != count)
    throw cli::UsageError("--" + name + " has " + std::to_string(words.size()) + " values: needs " +
                          std::to_string(count) + " (" + what + ")");
  std::vector<double> out;
  for (size_t i = 0; i < words.size(); ++i) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(words[i], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != words[i].size() || !std::isfinite(v))
      throw cli::UsageError("--" + name + " value " + std::to_string(i + 1) + " '" + words[i] + "' is not a number");
    out.push_back(v);
  }
  return out;
}

// Joint vector from degrees (revolute) / millimetres (prismatic); zeros when absent.
Eigen::VectorXd joints(const cli::ArgParser& p, const std::string& name, const arm::RobotModel& m) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(m.dof());
  if (!p.has(name)) return q;
  const auto v = parse_numbers(p, name, static_cast<size_t>(m.dof()), "one per joint, deg (prismatic: mm)");
  for (int i = 0; i < m.dof(); ++i)
    q[i] = v[static_cast<size_t>(i)] *
           (m.joint_types()[static_cast<size_t>(i)] == arm::JointType::kRevolute ? kDeg : 1e-3);
  return q;
}

double to_cli(const arm::RobotModel& m, int i, double v) {
  return v / (m.joint_types()[static_cast<size_t>(i)] == arm::JointType::kRevolute ? kDeg : 1e-3);
}

// Rounding noise (-0.000) is printed as 0.
double clean(double v) { return std::abs(v) < 5e-10 ? 0.0 : v; }

std::string joints_text(const arm::RobotModel& m, const Eigen::VectorXd& q) {
  std::string s;
  char buf[32];
  for (int i = 0; i < q.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%s%9.4f", i ? " " : "", clean(to_cli(m, i, q[i])));
    s += buf;
  }
  return s;
}

// Roll-pitch-yaw with R = Rz(yaw) Ry(pitch) Rx(roll) (URDF convention) [rad].
Eigen::Vector3d rpy(const Eigen::Matrix3d& R) {
  const double pitch = std::atan2(-R(2, 0), std::hypot(R(0, 0), R(1, 0)));
  if (std::abs(std::cos(pitch)) < 1e-9) return {std::atan2(-R(1, 2), R(1, 1)), pitch, 0.0};
  return {std::atan2(R(2, 1), R(2, 2)), pitch, std::atan2(R(1, 0), R(0, 0))};
}

void print_pose(const char* name, const Eigen::Isometry3d& X) {
  const Eigen::Vector3d p = (X.translation() * 1000.0).unaryExpr(&clean), r = (rpy(X.linear()) / kDeg).unaryExpr(&clean);
  std::printf("%-7s xyz [mm] %10.3f %10.3f %10.3f   rpy [deg] %9.4f %9.4f %9.4f\n", name, p.x(), p.y(), p.z(),
              r.x(), r.y(), r.z());
}

nlohmann::json matrix_json(const Eigen::MatrixXd& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < M.rows(); ++r) {
    std::vector<double> row(static_cast<size_t>(M.cols()));
    for (int c = 0; c < M.cols(); ++c) row[static_cast<size_t>(c)] = M(r, c);
    rows.push_back(row);
  }
  return rows;
}

std::vector<double> vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

int run_arm_fk(const Args& args) {
  cli::ArgParser p("arm fk", "forward kinematics: flange E and tool G poses in the base frame R");
  add_robot_options(p);
  p.list("q", "J1..Jn", "joint positions [deg] (prismatic: mm); default 0")
      .flag("links", "also print every link frame origin")
      .flag("json", "machine-readable output, SI units (rad, m, 4x4 matrices)");
  p.parse(args);
  const arm::RobotModel m = load_robot(p);
  const Eigen::VectorXd q = joints(p, "q", m);
  const Eigen::Isometry3d X_RE = arm::fk(m, q), X_RG = arm::fk_tool(m, q);
  const auto links = arm::link_poses(m, q);
  if (p.has("json")) {
    nlohmann::json j = {{"robot", m.name()}, {"q", vec(q)}, {"X_RE", matrix_json(X_RE.matrix())},
                        {"X_RG", matrix_json(X_RG.matrix())}};
    if (p.has("links")) {
      nlohmann::json L = nlohmann::json::array();
      for (const auto& X : links) L.push_back(matrix_json(X.matrix()));
      j["links"] = L;
    }
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("%s  q [deg] %s\n", m.name().c_str(), joints_text(m, q).c_str());
  print_pose("flange", X_RE);
  print_pose("tool", X_RG);
  if (p.has("links"))
    for (size_t i = 0; i < links.size(); ++i) print_pose(("L" + std::to_string(i + 1)).c_str(), links[i]);
  return 0;
}

int run_arm_ik(const Args& args) {
  cli::ArgParser p("arm ik",
                   "inverse kinematics of a pose: every analytic branch (AR4) or a numeric solution");
  add_robot_options(p);
  p.list("xyz", "X Y Z", "target position in R [mm]")
      .list("rpy", "R P Y", "target orientation, R = Rz(Y) Ry(P) Rx(R) [deg]; default 0 180 0 (tool down)")
      .option("frame", "tool|flange", "which frame the target names", "tool")
      .list("seed", "J1..Jn", "seed / current joints [deg]; default 0")
      .option("solver", "analytic|lm|bfgs", "analytic needs an OPW model (the AR4)", "analytic")
      .flag("json", "machine-readable output, SI units (rad, m)");
  p.parse(args);
  const arm::RobotModel m = load_robot(p);
  if (!p.has("xyz")) throw cli::UsageError("arm ik: --xyz X Y Z is required");
  const auto xyz = parse_numbers(p, "xyz", 3, "X Y Z mm");
  const auto r = p.has("rpy") ? parse_numbers(p, "rpy", 3, "roll pitch yaw deg") : std::vector<double>{0, 180, 0};
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]) * 1e-3;
  X.linear() = (Eigen::AngleAxisd(r[2] * kDeg, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(r[1] * kDeg, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(r[0] * kDeg, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  const std::string frame = *p.get("frame");
  if (frame != "tool" && frame != "flange")
    throw cli::UsageError("--frame '" + frame + "': must be tool or flange");
  const arm::IkTarget target = frame == "tool" ? arm::IkTarget::kTool : arm::IkTarget::kFlange;
  const Eigen::VectorXd seed = joints(p, "seed", m);
  const std::string solver = *p.get("solver");
  const bool json = p.has("json");
  nlohmann::json j = {{"robot", m.name()}, {"frame", frame}, {"solver", solver}, {"target", matrix_json(X.matrix())}};

  if (solver == "lm" || solver == "bfgs") {
    arm::IkNumericOptions o;
    o.target = target;
    auto res = solver == "lm" ? arm::ik_lm(m, X, seed, o) : arm::ik_bfgs(m, X, seed, o);
    if (!res) {
      std::fprintf(stderr, "error: %s\n", res.error().message.c_str());
      return 1;
    }
    if (json) {
      j["q"] = vec(res->q);
      j["iterations"] = res->iterations;
      j["attempts"] = res->attempts;
      j["error"] = res->error;
      std::printf("%s\n", j.dump().c_str());
    } else {
      std::printf("%s %s: q [deg] %s   (%d iterations, %d attempts, error %.3g)\n", m.name().c_str(),
                  solver.c_str(), joints_text(m, res->q).c_str(), res->iterations, res->attempts, res->error);
    }
    return 0;
  }
  if (solver != "analytic") throw cli::UsageError("--solver '" + solver + "': must be analytic, lm or bfgs");
  if (m.dof() != 6 || !m.opw())
    throw cli::UsageError("--solver analytic: robot '" + m.name() + "' has no OPW parameters; use --solver lm or bfgs");

  arm::IkAnalyticOptions ao;
  ao.target = target;
  const Eigen::Matrix<double, 6, 1> seed6 = seed;
  ao.q_seed = &seed6;
  auto branches = arm::ik_analytic(m, X, ao);
  if (!branches) {
    std::fprintf(stderr, "error: %s\n", branches.error().message.c_str());
    return 1;
  }
  arm::IkNearestOptions no;
  no.target = target;
  no.allow_wrist_singular = true;
  auto nearest = arm::ik_nearest(m, X, seed, no);
  if (json) {
    nlohmann::json B = nlohmann::json::array();
    for (const auto& b : branches->branch) {
      nlohmann::json e = {{"label", b.label.text()}, {"index", b.label.index()}, {"reachable", b.reachable},
                          {"within_limits", b.within_limits}, {"wrist_singular", b.wrist_singular}};
      if (b.reachable) e["q"] = vec(b.q);
      B.push_back(e);
    }
    j["branches"] = B;
    if (nearest) j["nearest"] = vec(*nearest);
    else j["error"] = nearest.error().message;
    std::printf("%s\n", j.dump().c_str());
    return nearest ? 0 : 1;
  }
  std::printf("%s analytic IK, target %s: %d of 8 branches reachable\n", m.name().c_str(), frame.c_str(),
              branches->reachable_count());
  std::printf("  #  branch              limits  q [deg] J1..J6\n");
  for (const auto& b : branches->branch) {
    if (!b.reachable) {
      std::printf("  %d  %-18s  -       unreachable\n", b.label.index(), b.label.text().c_str());
      continue;
    }
    std::printf("  %d  %-18s  %-6s  %s%s\n", b.label.index(), b.label.text().c_str(), b.within_limits ? "ok" : "out",
                joints_text(m, b.q).c_str(), b.wrist_singular ? "  (wrist singular)" : "");
  }
  if (!nearest) {
    std::fprintf(stderr, "error: %s\n", nearest.error().message.c_str());
    return 1;
  }
  std::printf("nearest to seed: %s\n", joints_text(m, *nearest).c_str());
  return 0;
}

int run_arm_jacobian(const Args& args) {
  cli::ArgParser p("arm jacobian", "Jacobian at q (rows wx wy wz vx vy vz), manipulability, conditioning");
  add_robot_options(p);
  p.list("q", "J1..Jn", "joint positions [deg] (prismatic: mm); default 0")
      .option("frame", "tool|space|body",
              "tool: TCP velocity and angular velocity in R; space: J_s in R; body: J_b in E", "tool")
      .flag("json", "machine-readable output, SI units");
  p.parse(args);
  const arm::RobotModel m = load_robot(p);
  const Eigen::VectorXd q = joints(p, "q", m);
  const std::string frame = *p.get("frame");
  arm::Matrix6Xd J;
  if (frame == "tool") J = arm::jacobian_tool_hybrid(m, q);
  else if (frame == "space") J = arm::jacobian_space(m, q);
  else if (frame == "body") J = arm::jacobian_body(m, q);
  else throw cli::UsageError("--frame '" + frame + "': must be tool, space or body");
  const double w = arm::manipulability(J), ic = arm::inverse_condition(J);
  if (p.has("json")) {
    nlohmann::json j = {{"robot", m.name()}, {"frame", frame}, {"q", vec(q)}, {"jacobian", matrix_json(J)},
                        {"manipulability", w}, {"inverse_condition", ic}};
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("%s %s Jacobian at q [deg] %s\n", m.name().c_str(), frame.c_str(), joints_text(m, q).c_str());
  std::printf("units: rad/s and m/s per rad/s of each joint (prismatic: per m/s)\n");
  const char* rows[6] = {"wx", "wy", "wz", "vx", "vy", "vz"};
  for (int r = 0; r < 6; ++r) {
    std::printf("  %s", rows[r]);
    for (int c = 0; c < J.cols(); ++c) std::printf(" %10.5f", J(r, c));
    std::printf("\n");
  }
  std::printf("manipulability sqrt(det(J J^T)) = %.6g, inverse condition = %.6g\n", w, ic);
  return 0;
}

}  // namespace chessarm::app
