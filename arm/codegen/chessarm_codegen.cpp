// chessarm_codegen: the build-time code generator of the arm module. Loads a robot description
// (the built-in AR4 variants or any URDF serial arm), traces the recursive dynamics
// symbolically and writes straight-line C++ (docs/arm_dynamics.md).
//
//   chessarm_codegen (--robot ar4-mk3 | --urdf FILE [--base LINK] [--tip LINK])
//                    --namespace NAME --out-cpp FILE --out-hpp FILE [--header-note TEXT]...
//                    [--gravity GX,GY,GZ] [--libm-trig] [--no-clones] [--prune-inertia EPS]
//                    [--stats]
//   chessarm_codegen --check (--robot ... | --urdf FILE [--base LINK] [--tip LINK])
//                    [--prune-inertia EPS]
//
// --out-hpp is the documented, self-contained header the .cpp includes (the build installs the
// AR4 ones as chessarm/arm/generated/ar4_mk{1,2,3}.hpp); each --header-note adds a line to its
// file comment. --libm-trig uses
// std::sin/std::cos instead of the generated fused_sincos (to measure what trig costs);
// --check only reads the description and builds the model (exit 0, or 2 with the error naming
// the element and its line): the configure-time check of chessarm_generate_dynamics.
// --no-clones leaves out the x86-64-v3 (AVX2 + FMA) clones with runtime dispatch, so the code
// is baseline x86-64 only (to measure what FMA gives). --prune-inertia EPS (off by default)
// treats as exact zero each product of inertia below EPS times its link's largest principal
// moment and each COM coordinate below EPS times its link's |c| (codegen/prune_inertia.hpp);
// the terms dropped are printed and listed in the header's file comment. Files are only
// rewritten when their content changes, so an unchanged model does not trigger a recompile.
// Exit codes: 0 ok, 1 failed to write, 2 bad arguments or invalid robot description.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "chessarm/arm/dynamics.hpp"
#include "chessarm/arm/robot_model.hpp"
#include "codegen/generate.hpp"
#include "codegen/prune_inertia.hpp"
#include "urdf_reader.hpp"

namespace {

bool write_if_changed(const std::string& path, const std::string& text) {
  {
    std::ifstream in(path, std::ios::binary);
    if (in) {
      std::stringstream ss;
      ss << in.rdbuf();
      if (ss.str() == text) return true;
    }
  }
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  return static_cast<bool>(out);
}

// The dynamics need the mass and inertia of every moving link: a link of the chain without an
// <inertial> is refused (RobotModel::from_urdf treats it as massless, which kinematics-only
// descriptions rely on).
void require_inertials(const std::string& path, const chessarm::arm::RobotModel& model) {
  namespace urdf_xml = chessarm::arm::urdf_xml;
  std::ifstream f(path);
  std::stringstream text;
  text << f.rdbuf();
  const std::string src = "URDF '" + path + "'";
  const urdf_xml::Robot r = urdf_xml::read(text.str(), src);
  for (const std::string& name : model.joint_names()) {
    const int jk = r.find_joint(name);
    if (jk < 0) continue;
    const urdf_xml::Joint& j = r.joints[static_cast<std::size_t>(jk)];
    const urdf_xml::Link& child = r.links[static_cast<std::size_t>(j.child_link)];
    if (!child.inertial) {
      throw std::invalid_argument(src + ": line " + std::to_string(child.line) + ": link '" +
                                  child.name + "' (moved by joint '" + j.name +
                                  "') has no <inertial>: the dynamics need the mass and inertia "
                                  "of every moving link");
    }
  }
}

[[noreturn]] void usage_error(const std::string& msg) {
  std::fprintf(stderr, "chessarm_codegen: %s\n", msg.c_str());
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace chessarm::arm;
  std::string robot, urdf, base, tip, ns, out_cpp, out_hpp, gravity, prune;
  bool prune_given = false;
  std::vector<std::string> header_notes;
  bool stats = false;
  bool libm_trig = false;
  bool no_clones = false;
  bool check = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage_error(a + " needs a value");
      return argv[++i];
    };
    if (a == "--robot") robot = value();
    else if (a == "--urdf") urdf = value();
    else if (a == "--base") base = value();
    else if (a == "--tip") tip = value();
    else if (a == "--namespace") ns = value();
    else if (a == "--out-cpp") out_cpp = value();
    else if (a == "--out-hpp") out_hpp = value();
    else if (a == "--header-note") {
      header_notes.push_back(value());
      if (header_notes.back().find_first_of("\r\n") != std::string::npos) {
        usage_error("--header-note must be one line (it becomes a /// comment line)");
      }
    }
    else if (a == "--gravity") gravity = value();
    else if (a == "--prune-inertia") {
      prune = value();
      prune_given = true;
    }
    else if (a == "--stats") stats = true;
    else if (a == "--libm-trig") libm_trig = true;
    else if (a == "--no-clones") no_clones = true;
    else if (a == "--check") check = true;
    else usage_error("unknown argument '" + a + "'");
  }
  if (robot.empty() == urdf.empty()) usage_error("give exactly one of --robot or --urdf");
  if (!check && ns.empty()) usage_error("--namespace is required");
  if (!check && out_cpp.empty()) usage_error("--out-cpp is required");
  if (!check && out_hpp.empty()) usage_error("--out-hpp is required");
  try {
    codegen::GenerateOptions options;
    options.name_space = ns;
    options.fast_trig = !libm_trig;
    options.simd_clones = !no_clones;
    options.header_notes = header_notes;
    if (!gravity.empty()) {
      double g[3];
      char tail = 0;
      if (std::sscanf(gravity.c_str(), "%lf,%lf,%lf%c", &g[0], &g[1], &g[2], &tail) != 3) {
        usage_error("--gravity '" + gravity + "': expected GX,GY,GZ in m/s^2");
      }
      options.g_R = {g[0], g[1], g[2]};
    }
    RobotModel model = [&] {
      if (!robot.empty()) {
        options.source_description = "the built-in " + robot + " model (RobotModel::ar4)";
        return RobotModel::ar4(parse_ar4_variant(robot));
      }
      UrdfOptions uo;
      uo.base_link = base;
      uo.tip_link = tip;
      const auto slash = urdf.find_last_of('/');
      options.source_description =
          "URDF " + (slash == std::string::npos ? urdf : urdf.substr(slash + 1));
      RobotModel m = RobotModel::from_urdf(urdf, uo);
      require_inertials(urdf, m);
      return m;
    }();
    std::vector<codegen::PrunedTerm> pruned;
    if (prune_given) {
      const double eps = codegen::parse_prune_eps(prune);
      pruned = codegen::prune_inertia(model, eps);
      const std::string head =
          "inertial terms treated as zero (--prune-inertia " + prune +
          ", relative to each link's own scale; the model computed is the description with "
          "these zero): " + std::to_string(pruned.size());
      options.header_notes.push_back(head);
      for (const auto& t : pruned) options.header_notes.push_back("  " + codegen::describe(t));
      std::printf("chessarm_codegen: %s: %s\n", options.source_description.c_str(), head.c_str());
      for (const auto& t : pruned) std::printf("  %s\n", codegen::describe(t).c_str());
    }
    const Dynamics dyn(model);
    if (check) {
      std::printf("chessarm_codegen: %s: a serial chain of %d joints, ok\n",
                  options.source_description.c_str(), model.dof());
      return 0;
    }
    const codegen::GeneratedCode code = codegen::generate(dyn.params(), options);
    const auto slash = out_hpp.find_last_of('/');
    const std::string include = slash == std::string::npos ? out_hpp : out_hpp.substr(slash + 1);
    if (!write_if_changed(out_hpp, code.header)) {
      std::fprintf(stderr, "chessarm_codegen: cannot write %s\n", out_hpp.c_str());
      return 1;
    }
    if (!write_if_changed(out_cpp, code.source(include))) {
      std::fprintf(stderr, "chessarm_codegen: cannot write %s\n", out_cpp.c_str());
      return 1;
    }
    if (stats) {
      for (const auto& f : code.functions) {
        std::printf("%-28s %5d mul %5d add/sub %4d neg %3d div %2d sin %2d cos  (%d flops)\n",
                    f.name.c_str(), f.ops.mul, f.ops.add + f.ops.sub, f.ops.neg, f.ops.div,
                    f.ops.sin, f.ops.cos, f.ops.flops());
      }
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "chessarm_codegen: %s\n", e.what());
    return 2;
  }
  return 0;
}
