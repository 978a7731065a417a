#include "config/app_config.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "cli/number_list.hpp"
#include "config/yaml_reader.hpp"
#include "chessarm/common/format.hpp"

#ifndef CHESSARM_SOURCE_DIR
#define CHESSARM_SOURCE_DIR "."
#endif
#ifndef CHESSARM_DATA_DIR
#define CHESSARM_DATA_DIR "/usr/local/share/chessarm"
#endif

namespace chessarm::app {
namespace {

using config::Section;

/// A number as a person writes it ("0.1", "15", "0.25").
std::string num(double v) { return format_number(v); }

/// sim.plant: each value finite within its range; none changed for a real arm.
void validate_plant(const arm::driver::PlantOptions& p, bool real_arm) {
  auto in_range = [](const char* key, double v, bool open_low, double hi, const char* rule) {
    const bool low_ok = open_low ? v > 0.0 : v >= 0.0;
    if (!std::isfinite(v) || !low_ok || v > hi) {
      throw std::invalid_argument(std::string("sim.plant.") + key + " = " + num(v) + ": must be " +
                                  (open_low ? "in (0, " : "in [0, ") + num(hi) + "] " + rule);
    }
  };
  in_range("torque_scale", p.torque_scale, true, SimSettings::kMaxPlantTorqueScale,
           "(a factor on every motor's pull-out torque; 1 = the datasheet motor)");
  in_range("pull_in_rpm", p.pull_in_rpm, true, SimSettings::kMaxPlantPullInRpm, "rpm at the motor");
  in_range("gripper_kg", p.payload.mass_kg, false, SimSettings::kMaxPlantMassKg,
           "kg (units are kilograms)");
  in_range("piece_kg", p.closed_payload.mass_kg, false, SimSettings::kMaxPlantMassKg,
           "kg (units are kilograms)");
  const arm::driver::PlantOptions d;
  const bool changed = p.enabled != d.enabled || p.torque_scale != d.torque_scale ||
                       p.pull_in_rpm != d.pull_in_rpm || p.payload.mass_kg != d.payload.mass_kg ||
                       p.closed_payload.mass_kg != d.closed_payload.mass_kg;
  if (real_arm && changed) {
    throw std::invalid_argument(
        "sim.plant: the real arm (arm.serial) has real drives and loads; the plant is the "
        "simulated arm's (leave sim.plant at its defaults with arm.serial)");
  }
}

void read_pieces(Section& s, board::BoardGeometry& g) {
  const char* names[6] = {"pawn", "knight", "bishop", "rook", "queen", "king"};
  for (int t = 0; t < 6; ++t) {
    s.section(names[t], [&](Section& p) {
      board::PieceDimensions& d = g.pieces[static_cast<std::size_t>(t)];
      p.get("height_m", d.height_m);
      p.get("grasp_height_m", d.grasp_height_m);
      p.get("base_diameter_m", d.base_diameter_m);
      p.get("grasp_diameter_m", d.grasp_diameter_m);
    });
  }
}

void read_board(Section& s, board::BoardGeometry& g) {
  const double square0 = g.square_size_m, border0 = g.border_width_m;
  double tag_size = g.tags.empty() ? 0.025 : g.tags.front().size_m;
  s.get("square_size_m", g.square_size_m);
  s.get("border_width_m", g.border_width_m);
  s.get("thickness_m", g.thickness_m);
  s.get("tag_size_m", tag_size);
  s.get("tag_family", g.tag_family);
  s.section("pieces", [&](Section& p) { read_pieces(p, g); });
  std::vector<board::TagPlacement> tags;
  s.list("tags", [&](Section& t) {
    board::TagPlacement tag;
    tag.size_m = tag_size;
    double yaw_deg = 0.0;
    t.get("id", tag.id);
    t.get("size_m", tag.size_m);
    t.get("x_m", tag.p_BM.x);
    t.get("y_m", tag.p_BM.y);
    t.get("yaw_deg", yaw_deg);
    tag.yaw_rad = yaw_deg * M_PI / 180.0;
    tags.push_back(tag);
  });
  const bool resized = g.square_size_m != square0 || g.border_width_m != border0 ||
                       (!g.tags.empty() && tag_size != g.tags.front().size_m);
  if (resized) {
    g.tags = board::BoardGeometry::default_tags(g.square_size_m, g.border_width_m, tag_size);
    g.tray_slots_B = board::BoardGeometry::default_tray_slots(g.square_size_m, g.border_width_m);
    g.reserve_slots =
        board::BoardGeometry::default_reserve_slots(g.square_size_m, g.border_width_m);
  }
  // An explicit layout replaces the default one; BoardGeometry::validate() checks it (ids
  // unique, tags in the border, no overlap).
  if (!tags.empty()) g.tags = std::move(tags);
}

}  // namespace

AppConfig AppConfig::defaults() {
  AppConfig c;
  // The firmware ramps at exactly the model's 30 deg/s^2; a trajectory planned at the full
  // limit leaves no room for the streamer's corrections and lags by degrees. 85 % keeps the
  // tracking error near half a degree (docs/arm_driver.md, measured on the emulator).
  c.planner.timing.limit_fraction = 0.85;
  // The arm rests out of the play camera's view: TCP 20 cm up, 4 cm beyond the board's far
  // edge (toward the base), so no square is behind it (docs/play.md "The arm in the play
  // camera"); the planner's own default hovers over ranks 6-7 and hides 11 squares there.
  c.planner.home_tcp_B = {0.195, 0.43};
  c.planner.home_height_m = 0.20;
  return c;
}

AppConfig AppConfig::load(const std::string& path) {
  AppConfig c = defaults();
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::invalid_argument("config file " + path + ": cannot be read");
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument("config file " + path + ": not valid YAML (line " +
                                std::to_string(e.mark.line + 1) + ", column " +
                                std::to_string(e.mark.column + 1) + ": " + e.msg + ")");
  }
  Section top(root, "", path);
  top.section("game", [&](Section& s) {
    s.get("person_color", c.game.person_color);
    s.get("game_dir", c.game.game_dir);
    s.get("max_plies", c.game.max_plies);
    s.get("resign_cp", c.game.resign_cp);
    s.get("resign_moves", c.game.resign_moves);
    s.get("confirm", c.game.confirm);
    s.get("opponent", c.game.opponent);
    s.get("script", c.game.script);
    s.get("opponent_skill", c.game.opponent_skill);
    s.get("opponent_nodes", c.game.opponent_nodes);
    s.get("think_frames", c.game.think_frames);
  });
  top.section("engine", [&](Section& s) {
    s.get("path", c.engine.path);
    s.get("elo", c.engine.elo);
    s.get("movetime_ms", c.engine.movetime_ms);
    auto nodes = static_cast<double>(c.engine.nodes);
    s.get("nodes", nodes);
    c.engine.nodes = static_cast<long long>(nodes);
    s.get("options", c.engine.options);
  });
  top.section("arm", [&](Section& s) {
    s.get("serial", c.arm.serial);
    s.get("gripper_serial", c.arm.gripper_serial);
    s.get("protocol", c.arm.protocol);
    s.get("model", c.arm.model);
    s.get("baud", c.arm.baud);
    s.get("speed", c.arm.speed);
    s.get("calibrate", c.arm.calibrate);
  });
  top.section("camera", [&](Section& s) {
    s.get("source", c.camera.source);
    s.get("calibration", c.camera.calibration);
    s.get("hand_eye", c.camera.hand_eye);
    s.get("board_corners_px", c.camera.board_corners_px);
    s.get("board_grid", c.camera.board_grid);
    s.get("square_reader", c.camera.square_reader);
  });
  top.section("hand_eye", [&](Section& s) {
    s.section("tag_mount", [&](Section& m) {
      m.get("preset", c.hand_eye.tag_mount);
      m.get("xyz_m", c.hand_eye.tag_mount_xyz_m);
      m.get("rpy_deg", c.hand_eye.tag_mount_rpy_deg);
    });
  });
  top.section("sim", [&](Section& s) {
    int seed = static_cast<int>(c.sim.seed);
    s.get("seed", seed);
    if (seed < 0) s.error("seed", std::to_string(seed), "must be >= 0");
    c.sim.seed = static_cast<unsigned>(seed);
    s.get("noise_sigma", c.sim.noise_sigma);
    s.get("light_intensity", c.sim.light_intensity);
    s.get("light_dir_B", c.sim.light_dir_B);
    s.get("placement_noise_m", c.sim.placement_noise_m);
    s.get("draw_arm", c.sim.draw_arm);
    s.get("camera_eye_B", c.sim.camera_eye_B);
    s.get("camera_target_B", c.sim.camera_target_B);
    s.get("board_offset_x_m", c.sim.board_offset_x_m);
    s.get("board_offset_y_m", c.sim.board_offset_y_m);
    s.get("board_offset_yaw_deg", c.sim.board_offset_yaw_deg);
    s.section("plant", [&](Section& p) {
      arm::driver::PlantOptions& o = c.sim.plant;
      p.get("enabled", o.enabled);
      p.get("torque_scale", o.torque_scale);
      p.get("pull_in_rpm", o.pull_in_rpm);
      p.get("gripper_kg", o.payload.mass_kg);
      p.get("piece_kg", o.closed_payload.mass_kg);
    });
    s.section("physics", [&](Section& p) {
      sim::PhysicsConfig& f = c.sim.physics;
      p.get("enabled", c.sim.physics_enabled);
      p.get("grasp_squeeze_m", c.sim.grasp_squeeze_m);
      p.get("step_s", f.step_s);
      p.get("solver_iterations", f.solver_iterations);
      p.section("piece_mass_kg", [&](Section& m) {
        for (int t = 0; t < 6; ++t) {
          m.get(std::string(board::to_string(static_cast<board::PieceType>(t))),
                f.piece_mass_kg[static_cast<std::size_t>(t)]);
        }
      });
      p.get("base_mass_fraction", f.base_mass_fraction);
      p.get("friction_felt", f.friction_felt);
      p.get("friction_finger", f.friction_finger);
      p.get("friction_piece", f.friction_piece);
      p.get("restitution", f.restitution);
      p.get("rolling_friction", f.rolling_friction);
      p.get("grip_force_n", f.grip_force_n);
      p.get("grip_saturation_m", f.grip_saturation_m);
      p.get("jaw_speed_m_s", f.jaw_speed_m_s);
      p.get("finger_mass_kg", f.finger_mass_kg);
    });
  });
  top.section("board", [&](Section& s) { read_board(s, c.planner.board); });
  top.section("planner", [&](Section& s) {
    double x_centre = 0.40, y_offset = -0.03;
    bool moved = false;
    s.section("board_pose", [&](Section& b) {
      b.get("x_centre_m", x_centre);
      b.get("y_offset_m", y_offset);
      moved = true;
    });
    if (moved) {
      c.planner.X_RB = planner::board_pose(x_centre, y_offset,
                                           c.planner.table_z_m + c.planner.board.thickness_m,
                                           c.planner.board.outer_size_m());
    }
    s.get("transit_margin_m", c.planner.transit_margin_m);
    s.get("finger_clearance_m", c.planner.finger_clearance_m);
    s.get("blend_radius_rad", c.planner.blend_radius_rad);
    s.get("home_height_m", c.planner.home_height_m);
    std::vector<double> home{c.planner.home_tcp_B.x(), c.planner.home_tcp_B.y()};
    s.get("home_tcp_B", home);
    if (home.size() != 2 || !(std::abs(home[0]) <= 1.0 && std::abs(home[1]) <= 1.0)) {
      s.error("home_tcp_B", std::to_string(home.size()) + " numbers",
              "must be 2 numbers (x, y in the board frame) within +-1 m");
    }
    c.planner.home_tcp_B = {home[0], home[1]};
  });
  top.finish();
  c.validate();
  return c;
}

std::optional<sim::PhysicsConfig> sim_physics_config(const AppConfig& config) {
  if (!config.sim.physics_enabled) return std::nullopt;
  sim::PhysicsConfig p = config.sim.physics;
  const planner::GripperGeometry& g = config.planner.gripper;
  p.fingers = {g.finger_length_m, g.finger_width_m, g.finger_thickness_m, g.max_opening_m};
  return p;
}

void AppConfig::validate() const {
  if (game.person_color != "white" && game.person_color != "black") {
    throw std::invalid_argument("game.person_color = '" + game.person_color +
                                "': must be white or black");
  }
  if (game.opponent != "engine" && game.opponent != "script" && game.opponent != "stdin") {
    throw std::invalid_argument("game.opponent = '" + game.opponent +
                                "': must be engine, script or stdin");
  }
  if (game.opponent == "script" && game.script.empty()) {
    throw std::invalid_argument("game.script = '': opponent 'script' needs a moves file");
  }
  if (game.max_plies < 1) {
    throw std::invalid_argument("game.max_plies = " + std::to_string(game.max_plies) +
                                ": must be >= 1");
  }
  if (game.opponent_skill < 0 || game.opponent_skill > 20) {
    throw std::invalid_argument("game.opponent_skill = " + std::to_string(game.opponent_skill) +
                                ": must be in [0, 20]");
  }
  if (engine.movetime_ms < 1) {
    throw std::invalid_argument("engine.movetime_ms = " + std::to_string(engine.movetime_ms) +
                                ": must be >= 1");
  }
  if (!(arm.speed > 0.0) || arm.speed > 1000.0) {
    throw std::invalid_argument("arm.speed = " + std::to_string(arm.speed) +
                                ": must be in (0, 1000]");
  }
  if (hand_eye.tag_mount != "paddle" && hand_eye.tag_mount != "flat") {
    throw std::invalid_argument("hand_eye.tag_mount.preset = '" + hand_eye.tag_mount +
                                "': must be paddle or flat");
  }
  const std::vector<double>& xyz = hand_eye.tag_mount_xyz_m;
  if (!xyz.empty() && xyz.size() != 3) {
    throw std::invalid_argument("hand_eye.tag_mount.xyz_m: must have 3 numbers (x, y, z in the "
                                "tool frame G) [m] or be empty");
  }
  for (const double v : xyz) {
    if (!(std::abs(v) <= HandEyeSettings::kMaxOffsetM)) {
      throw std::invalid_argument("hand_eye.tag_mount.xyz_m = " + num(v) +
                                  ": each must be within +-" + num(HandEyeSettings::kMaxOffsetM) +
                                  " m of the TCP (units are metres)");
    }
  }
  const std::vector<double>& rpy = hand_eye.tag_mount_rpy_deg;
  if (!rpy.empty() && rpy.size() != 3) {
    throw std::invalid_argument("hand_eye.tag_mount.rpy_deg: must have 3 numbers (roll, pitch, "
                                "yaw) [deg] or be empty");
  }
  for (const double v : rpy) {
    if (!(std::abs(v) <= 360.0)) {
      throw std::invalid_argument("hand_eye.tag_mount.rpy_deg = " + num(v) +
                                  ": each must be within +-360 deg");
    }
  }
  if (!camera.board_corners_px.empty() && camera.board_corners_px.size() != 8) {
    throw std::invalid_argument("camera.board_corners_px: must have 8 numbers (x, y of the "
                                "outer corners of a1, h1, h8, a8 in raw pixels) or be empty, "
                                "not " + std::to_string(camera.board_corners_px.size()));
  }
  for (const double v : camera.board_corners_px) {
    if (!(std::abs(v) <= 1e5)) {
      throw std::invalid_argument("camera.board_corners_px = " + num(v) +
                                  ": each must be a pixel coordinate within +-100000");
    }
  }
  if (camera.board_grid && !camera.board_corners_px.empty()) {
    throw std::invalid_argument("camera.board_grid = true: the board is either found "
                                "(board_grid) or given (board_corners_px), not both");
  }
  if (camera.square_reader != "auto" && camera.square_reader != "renderer" &&
      camera.square_reader != "set") {
    throw std::invalid_argument("camera.square_reader = '" + camera.square_reader +
                                "': must be auto, renderer or set");
  }
  if (sim.light_dir_B.size() != 3) {
    throw std::invalid_argument("sim.light_dir_B: must have 3 numbers (x, y, z in B)");
  }
  if (!sim.camera_eye_B.empty() && sim.camera_eye_B.size() != 3) {
    throw std::invalid_argument("sim.camera_eye_B: must have 3 numbers (x, y, z in B) [m]");
  }
  if (!sim.camera_target_B.empty() && sim.camera_target_B.size() != 3) {
    throw std::invalid_argument("sim.camera_target_B: must have 3 numbers (x, y, z in B) [m]");
  }
  auto bounded = [](const char* key, double v, double bound, const char* unit) {
    if (!(std::abs(v) <= bound)) {
      throw std::invalid_argument(std::string("sim.") + key + " = " + num(v) + ": must be in [-" +
                                  num(bound) + ", " + num(bound) + "] " + unit);
    }
  };
  bounded("board_offset_x_m", sim.board_offset_x_m, SimSettings::kMaxBoardOffsetM, "m");
  bounded("board_offset_y_m", sim.board_offset_y_m, SimSettings::kMaxBoardOffsetM, "m");
  bounded("board_offset_yaw_deg", sim.board_offset_yaw_deg, SimSettings::kMaxBoardOffsetYawDeg,
          "deg");
  const bool offset = sim.board_offset_x_m != 0 || sim.board_offset_y_m != 0 ||
                      sim.board_offset_yaw_deg != 0;
  if (offset && (!arm.serial.empty() || !camera.source.empty())) {
    const std::string real = !arm.serial.empty() && !camera.source.empty()
                                 ? "the real arm (arm.serial) and camera (camera.source) work"
                             : !arm.serial.empty() ? "the real arm (arm.serial) works"
                                                   : "the real camera (camera.source) looks";
    throw std::invalid_argument("sim.board_offset: " + real +
                                " on the real board; the offset is for the simulation only "
                                "(simulated arm and camera)");
  }
  validate_plant(sim.plant, !arm.serial.empty());
  planner.validate();
  // The simulated world's bodies, checked whether or not physics is on: a config is checked
  // whole, and a bad key is named before anything starts.
  sim::PhysicsConfig physics = sim.physics;
  physics.fingers = {planner.gripper.finger_length_m, planner.gripper.finger_width_m,
                     planner.gripper.finger_thickness_m, planner.gripper.max_opening_m};
  physics.validate(planner.board);
  if (!(sim.grasp_squeeze_m >= 0.0 && sim.grasp_squeeze_m <= 0.005)) {
    throw std::invalid_argument("sim.physics.grasp_squeeze_m = " +
                                std::to_string(sim.grasp_squeeze_m) + ": must be in [0, 0.005] m");
  }
}

namespace {
void check_board_offset_bounds(const std::string& what, const std::vector<double>& v) {
  if (std::abs(v[0]) > SimSettings::kMaxBoardOffsetM ||
      std::abs(v[1]) > SimSettings::kMaxBoardOffsetM) {
    throw std::invalid_argument(what + ": the shift must be within +-" +
                                num(SimSettings::kMaxBoardOffsetM) +
                                " m in x and y (units are metres)");
  }
  if (std::abs(v[2]) > SimSettings::kMaxBoardOffsetYawDeg) {
    throw std::invalid_argument(what + ": the yaw must be within +-" +
                                num(SimSettings::kMaxBoardOffsetYawDeg) + " deg");
  }
}
}  // namespace

void SimSettings::set_board_offset(const std::string& text) {
  const std::string what = "--sim-board-offset '" + text + "'";
  const std::vector<double> v =
      cli::parse_number_list("sim-board-offset", text, {3, 3, "DX,DY [m],YAW [deg]"});
  check_board_offset_bounds(what, v);
  board_offset_x_m = v[0];
  board_offset_y_m = v[1];
  board_offset_yaw_deg = v[2];
}

std::vector<double> SimSettings::board_offset() const {
  return {board_offset_x_m, board_offset_y_m, board_offset_yaw_deg};
}

void SimSettings::resume_board_offset(const std::vector<double>& stored) {
  const std::vector<double> was = stored.empty() ? std::vector<double>{0, 0, 0} : stored;
  const auto finite = [](double x) { return std::isfinite(x); };
  if (was.size() != 3 || !std::all_of(was.begin(), was.end(), finite)) {
    throw std::invalid_argument(
        "the game's set-up: sim_board_offset must be 3 numbers [x_m, y_m, yaw_deg]");
  }
  check_board_offset_bounds("the game's set-up: sim_board_offset", was);
  const std::vector<double> now = board_offset();
  const bool given = now != std::vector<double>{0, 0, 0};
  if (given && now != was) {
    throw std::invalid_argument("sim.board_offset " + num(now[0]) + "," + num(now[1]) + "," +
                                num(now[2]) + " differs from the game's " + num(was[0]) + "," +
                                num(was[1]) + "," + num(was[2]) +
                                " (the board cannot move in a resumed game; give the game's "
                                "offset or none)");
  }
  board_offset_x_m = was[0];
  board_offset_y_m = was[1];
  board_offset_yaw_deg = was[2];
}

Eigen::Isometry3d sim_board_pose_true(const AppConfig& config) {
  const double half = config.planner.board.outer_size_m() / 2;
  const Eigen::Vector3d c(half, half, 0);
  const Eigen::Vector3d d(config.sim.board_offset_x_m, config.sim.board_offset_y_m, 0);
  Eigen::Isometry3d X_BnBt = Eigen::Isometry3d::Identity();
  X_BnBt.linear() =
      Eigen::AngleAxisd(config.sim.board_offset_yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  X_BnBt.translation() = c + d - X_BnBt.linear() * c;
  return config.planner.X_RB * X_BnBt;
}

std::string resolve_data_path(const std::string& path) {
  namespace fs = std::filesystem;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path)) return path;
  for (const fs::path& base : {fs::path(CHESSARM_SOURCE_DIR), fs::path(CHESSARM_DATA_DIR)}) {
    fs::path p = base / path;
    if (fs::exists(p)) return p.string();
    // Installed data drops the leading "assets/".
    fs::path rel(path);
    if (!rel.empty() && *rel.begin() == "assets") {
      fs::path rest;
      for (auto it = std::next(rel.begin()); it != rel.end(); ++it) rest /= *it;
      if (fs::exists(base / rest)) return (base / rest).string();
    }
  }
  return path;
}

}  // namespace chessarm::app
