// chessarm arm id: inverse dynamics of the AR4 (or any URDF arm) at one state.
// Degrees (deg, deg/s, deg/s^2; mm for prismatic joints) on the command line; the output is
// N m per joint, and with --json every quantity in SI (rad, N m, kg m^2).
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "chessarm/arm/dynamics.hpp"
#include "chessarm/arm/generated/ar4_mk3.hpp"
#include "chessarm/arm/robot_model.hpp"
#include "cli/args.hpp"
#include "commands/commands.hpp"

namespace chessarm::app {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Reads `--name` values (n of them, or none = zeros) in CLI units and converts to SI.
Eigen::VectorXd joint_values(const cli::ArgParser& p, const std::string& name,
                             const arm::RobotModel& model) {
  const int n = model.dof();
  Eigen::VectorXd v = Eigen::VectorXd::Zero(n);
  if (!p.has(name)) return v;
  const std::vector<std::string> words = p.get_all(name);
  if (static_cast<int>(words.size()) != n) {
    throw cli::UsageError("--" + name + " has " + std::to_string(words.size()) +
                          " values: the robot has " + std::to_string(n) + " joints");
  }
  for (int i = 0; i < n; ++i) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(words[static_cast<std::size_t>(i)], &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != words[static_cast<std::size_t>(i)].size() || !std::isfinite(x)) {
      throw cli::UsageError("--" + name + " value " + std::to_string(i + 1) + " '" +
                            words[static_cast<std::size_t>(i)] + "' is not a number");
    }
    const bool revolute = model.joint_types()[static_cast<std::size_t>(i)] ==
                          arm::JointType::kRevolute;
    v(i) = revolute ? x * kDegToRad : x * 1e-3;
  }
  return v;
}

std::vector<double> numbers(const std::vector<std::string>& words, std::size_t count,
                            const std::string& name) {
  if (words.size() != count) {
    throw cli::UsageError("--" + name + " needs " + std::to_string(count) + " values, got " +
                          std::to_string(words.size()));
  }
  std::vector<double> out;
  for (const auto& w : words) {
    std::size_t used = 0;
    double x = 0;
    try {
      x = std::stod(w, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != w.size() || !std::isfinite(x)) {
      std::string message = "--";
      message.append(name).append(" value '").append(w).append("' is not a number");
      throw cli::UsageError(message);
    }
    out.push_back(x);
  }
  return out;
}

std::vector<double> to_std(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

}  // namespace

int run_arm_id(const Args& args) {
  cli::ArgParser p("arm id",
                   "inverse dynamics tau = M(q) qdd + c(q, qd) + g(q) + J^T F at one state");
  p.option("robot", "NAME", "ar4-mk1 | ar4-mk2 | ar4-mk3", "ar4-mk3")
      .option("urdf", "FILE", "load the robot from a URDF instead of --robot")
      .option("tip", "LINK", "URDF flange link (default: the chain's single leaf)")
      .list("q", "J1..Jn", "joint positions [deg] (prismatic: mm); default 0")
      .list("qd", "J1..Jn", "joint velocities [deg/s] (prismatic: mm/s); default 0")
      .list("qdd", "J1..Jn", "joint accelerations [deg/s^2] (prismatic: mm/s^2); default 0")
      .list("wrench", "MX MY MZ FX FY FZ",
            "wrench the flange exerts on the environment, in flange frame E [N m, N]")
      .list("gravity", "GX GY GZ", "gravity in the base frame [m/s^2]; default 0 0 -9.80665")
      .flag("mass-matrix", "also print the mass matrix M(q)")
      .flag("generated", "use the generated AR4 MK3 code (--robot ar4-mk3, default gravity)")
      .flag("json", "machine-readable output, SI units (rad, N m, kg m^2)");
  p.parse(args);

  const arm::RobotModel model = [&] {
    if (p.has("urdf")) {
      arm::UrdfOptions o;
      o.tip_link = p.get_or("tip", "");
      return arm::RobotModel::from_urdf(*p.get("urdf"), o);
    }
    return arm::RobotModel::ar4(arm::parse_ar4_variant(*p.get("robot")));
  }();
  const int n = model.dof();
  const Eigen::VectorXd q = joint_values(p, "q", model);
  const Eigen::VectorXd qd = joint_values(p, "qd", model);
  const Eigen::VectorXd qdd = joint_values(p, "qdd", model);
  arm::Vector6d wrench = arm::Vector6d::Zero();
  if (p.has("wrench")) {
    const auto w = numbers(p.get_all("wrench"), 6, "wrench");
    for (int i = 0; i < 6; ++i) wrench(i) = w[static_cast<std::size_t>(i)];
  }
  Eigen::Vector3d g = arm::standard_gravity();
  if (p.has("gravity")) {
    const auto gv = numbers(p.get_all("gravity"), 3, "gravity");
    g = {gv[0], gv[1], gv[2]};
  }

  const arm::Dynamics dyn(model);
  Eigen::VectorXd tau(n);
  std::string method = "recursive";
  if (p.has("generated")) {
    if (p.has("urdf") || p.get("robot") != std::optional<std::string>("ar4-mk3") ||
        p.has("gravity")) {
      throw cli::UsageError(
          "--generated needs --robot ar4-mk3 and the default gravity (the compiled-in "
          "constants)");
    }
    arm::generated::ar4_mk3::inverse_dynamics_wrench(q.data(), qd.data(), qdd.data(),
                                                     wrench.data(), tau.data());
    method = "generated";
  } else {
    tau = dyn.inverse_dynamics(q, qd, qdd, g, wrench);
  }
  const Eigen::VectorXd g_tau = dyn.gravity_torques(q, g);
  const Eigen::VectorXd c_tau = dyn.coriolis(q, qd);
  const Eigen::MatrixXd M = dyn.mass_matrix(q);

  if (p.has("json")) {
    nlohmann::json j = {{"robot", model.name()},
                        {"method", method},
                        {"q", to_std(q)},
                        {"qd", to_std(qd)},
                        {"qdd", to_std(qdd)},
                        {"gravity_m_s2", {g.x(), g.y(), g.z()}},
                        {"wrench_E", to_std(wrench)},
                        {"tau", to_std(tau)},
                        {"gravity_torques", to_std(g_tau)},
                        {"coriolis", to_std(c_tau)}};
    if (p.has("mass-matrix")) {
      nlohmann::json rows = nlohmann::json::array();
      for (int r = 0; r < n; ++r) rows.push_back(to_std(M.row(r).transpose()));
      j["mass_matrix"] = rows;
    }
    std::printf("%s\n", j.dump().c_str());
    return 0;
  }
  std::printf("%s inverse dynamics (%s), gravity (%.5g, %.5g, %.5g) m/s^2\n",
              model.name().c_str(), method.c_str(), g.x(), g.y(), g.z());
  std::printf("joint        tau [N m]   gravity [N m]  coriolis [N m]\n");
  for (int i = 0; i < n; ++i) {
    std::printf("%-8s %13.6f %15.6f %15.6f\n",
                model.joint_names()[static_cast<std::size_t>(i)].c_str(), tau(i), g_tau(i),
                c_tau(i));
  }
  if (p.has("mass-matrix")) {
    std::printf("mass matrix M(q) [kg m^2]:\n");
    for (int r = 0; r < n; ++r) {
      for (int c = 0; c < n; ++c) std::printf(" %12.6g", M(r, c));
      std::printf("\n");
    }
  }
  return 0;
}

}  // namespace chessarm::app
