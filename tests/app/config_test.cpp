// AppConfig::load: the shipped default file, strict keys and types, and an explicit tag layout.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "config/app_config.hpp"

using chessarm::app::AppConfig;

namespace {
std::string write_config(const char* name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / (std::string("chessarm_cfg_") + name);
  std::ofstream(path) << text;
  return path.string();
}

std::string load_error(const std::string& path) {
  try {
    (void)AppConfig::load(path);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("Config: the shipped default.yaml loads and equals the built-in defaults") {
  const AppConfig c = AppConfig::load(CHESSARM_SOURCE_DIR "/assets/config/default.yaml");
  const AppConfig d = AppConfig::defaults();
  CHECK(c.engine.movetime_ms == d.engine.movetime_ms);
  CHECK(c.arm.speed == d.arm.speed);
  CHECK(c.planner.board.tags.size() == 8);
  CHECK(c.planner.board.tags.size() == d.planner.board.tags.size());
}

TEST_CASE("Config: an unknown key, a wrong type and broken YAML are named") {
  const std::string unknown = write_config("unknown.yaml", "engine:\n  movetme_ms: 100\n");
  CHECK(load_error(unknown) == "unknown key 'engine.movetme_ms' in " + unknown);
  const std::string type = write_config("type.yaml", "arm:\n  speed: fast\n");
  CHECK(load_error(type) == "arm.speed = 'fast' in " + type + ": must be a number");
  const std::string broken = write_config("broken.yaml", "game: [1, 2\n");
  CHECK(load_error(broken).find("config file " + broken + ": not valid YAML (line ") == 0);
  const std::string key = write_config("key.yaml", "? [a, b]\n: 1\n");
  CHECK(load_error(key).find("keys must be plain names") != std::string::npos);
}

TEST_CASE("Config: an explicit board tag layout replaces the default and is validated") {
  const std::string two = write_config(
      "tags.yaml",
      "board:\n  tags:\n"
      "    - {id: 11, x_m: 0.0175, y_m: 0.0175}\n"
      "    - {id: 12, size_m: 0.02, x_m: 0.3725, y_m: 0.3725, yaw_deg: 90}\n");
  const AppConfig c = AppConfig::load(two);
  REQUIRE(c.planner.board.tags.size() == 2);
  CHECK(c.planner.board.tags[0].id == 11);
  CHECK(c.planner.board.tags[0].size_m == 0.025);  // tag_size_m's default
  CHECK(c.planner.board.tags[1].size_m == 0.02);
  CHECK(c.planner.board.tags[1].yaw_rad == doctest::Approx(M_PI / 2));

  const std::string dup = write_config(
      "dup.yaml",
      "board:\n  tags:\n    - {id: 3, x_m: 0.0175, y_m: 0.0175}\n"
      "    - {id: 3, x_m: 0.3725, y_m: 0.3725}\n");
  CHECK(load_error(dup).find("tags[1].id = 3: duplicates tags[0].id") != std::string::npos);
  const std::string on_squares =
      write_config("squares.yaml", "board:\n  tags:\n    - {id: 0, x_m: 0.2, y_m: 0.2}\n");
  CHECK(load_error(on_squares).find("tags must lie in the border") != std::string::npos);
  const std::string typo =
      write_config("typo.yaml", "board:\n  tags:\n    - {id: 0, x: 0.0175, y_m: 0.0175}\n");
  CHECK(load_error(typo) == "unknown key 'board.tags[0].x' in " + typo);
}

TEST_CASE("Config: the simulated board offset moves the true board pose about the board centre") {
  SUBCASE("from the file") {
    const std::string path = write_config(
        "offset.yaml",
        "sim:\n  board_offset_x_m: 0.03\n  board_offset_y_m: -0.02\n  board_offset_yaw_deg: 3\n");
    const AppConfig c = AppConfig::load(path);
    CHECK(c.sim.board_offset_x_m == 0.03);
    CHECK(c.sim.board_offset_y_m == -0.02);
    CHECK(c.sim.board_offset_yaw_deg == 3.0);
  }
  SUBCASE("the pose: the centre moves by (dx, dy) in the nominal board frame, the axes turn by yaw") {
    AppConfig c = AppConfig::defaults();
    c.sim.set_board_offset("0.03,-0.02,3");
    const Eigen::Isometry3d X_RBn = c.planner.X_RB, X_RBt = chessarm::app::sim_board_pose_true(c);
    const double half = c.planner.board.outer_size_m() / 2;
    const Eigen::Vector3d centre(half, half, 0);
    const Eigen::Vector3d moved = X_RBn.inverse() * (X_RBt * centre) - centre;
    CHECK(moved.x() == doctest::Approx(0.03));
    CHECK(moved.y() == doctest::Approx(-0.02));
    CHECK(moved.z() == doctest::Approx(0.0).epsilon(1e-12));
    const Eigen::AngleAxisd turn(X_RBn.linear().transpose() * X_RBt.linear());
    CHECK(turn.angle() == doctest::Approx(3 * M_PI / 180));
    CHECK(turn.axis().z() == doctest::Approx(1.0));
    CHECK(chessarm::app::sim_board_pose_true(AppConfig::defaults()).isApprox(X_RBn));
  }
}

TEST_CASE("Config: a board offset beyond its bounds or badly written is refused by name") {
  auto offset_error = [](const std::string& text) -> std::string {
    AppConfig c = AppConfig::defaults();
    try {
      c.sim.set_board_offset(text);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  CHECK(offset_error("0.03,-0.02") ==
        "--sim-board-offset '0.03,-0.02': needs 3 numbers DX,DY [m],YAW [deg]");
  CHECK(offset_error("0.03,x,3") == "--sim-board-offset '0.03,x,3': 'x' is not a number");
  CHECK(offset_error("30,0,0") ==
        "--sim-board-offset '30,0,0': the shift must be within +-0.1 m in x and y (units are "
        "metres)");
  CHECK(offset_error("0,0,-16") == "--sim-board-offset '0,0,-16': the yaw must be within +-15 deg");
  CHECK(offset_error("0.1,-0.1,15").empty());
  const std::string path = write_config("offset_far.yaml", "sim:\n  board_offset_yaw_deg: 20\n");
  CHECK(load_error(path) == "sim.board_offset_yaw_deg = 20: must be in [-15, 15] deg");
  AppConfig hw = AppConfig::defaults();
  hw.arm.serial = "/dev/ttyACM0";
  hw.camera.source = "0";
  hw.sim.board_offset_x_m = 0.01;
  CHECK_THROWS_WITH_AS(hw.validate(),
                       "sim.board_offset: the real arm and camera see the real board; the offset "
                       "is for the simulation only",
                       std::invalid_argument);
}
