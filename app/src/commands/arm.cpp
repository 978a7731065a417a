// chessarm arm VERB ...: dispatcher for the arm subcommands. Each verb is its own function;
// add a row to the table for a new one (model verbs fk|ik|id: arm-kin; link verbs: arm-driver).
#include <cstdio>
#include <string>

#include "commands/commands.hpp"

namespace chessarm::app {
namespace {

struct Verb {
  const char* name;
  const char* summary;
  int (*run)(const Args&);
};

const Verb kVerbs[] = {
    {"connect", "open the Teensy, handshake, print firmware and model", run_arm_connect},
    {"state", "measured joint positions and velocities", run_arm_state},
    {"home", "move to q = 0", run_arm_home},
    {"calibrate", "limit-switch calibration (all joints or --joints MASK)", run_arm_calibrate},
    {"move-joints", "point-to-point joint move, --deg J1..J6", run_arm_move_joints},
    {"gripper", "open | close | width --width-mm MM", run_arm_gripper},
    {"park", "move to the park pose", run_arm_park},
    {"id", "inverse dynamics at a state: tau, gravity, Coriolis, M(q)", run_arm_id},
    {"fk", "forward kinematics: flange and tool pose at --q J1..J6 [deg]", run_arm_fk},
    {"ik", "inverse kinematics of --xyz/--rpy: every analytic branch + nearest", run_arm_ik},
    {"jacobian", "Jacobian, manipulability and conditioning at --q", run_arm_jacobian},
};

void usage(std::FILE* out) {
  std::fprintf(out, "usage: chessarm arm VERB [options]   (chessarm arm VERB --help)\n\n");
  for (const auto& v : kVerbs) std::fprintf(out, "  %-12s %s\n", v.name, v.summary);
}

}  // namespace

int run_arm(const Args& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    usage(args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  // `chessarm arm --robot ar4-mk2 fk ...` (robot options before the verb) is the same as
  // `chessarm arm fk --robot ar4-mk2 ...`.
  Args rest = args;
  Args robot;
  while (rest.size() >= 2 && (rest[0] == "--robot" || rest[0] == "--urdf" || rest[0] == "--tip")) {
    robot.insert(robot.end(), rest.begin(), rest.begin() + 2);
    rest.erase(rest.begin(), rest.begin() + 2);
  }
  if (rest.empty()) {
    usage(stderr);
    return 2;
  }
  for (const auto& v : kVerbs) {
    if (rest[0] != v.name) continue;
    Args verb_args(rest.begin() + 1, rest.end());
    verb_args.insert(verb_args.end(), robot.begin(), robot.end());
    return v.run(verb_args);
  }
  std::fprintf(stderr, "error: arm: unknown verb '%s' (chessarm arm --help lists them)\n",
               rest[0].c_str());
  return 2;
}

}  // namespace chessarm::app
