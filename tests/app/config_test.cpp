// AppConfig::load: the shipped default file, strict keys and types, and an explicit tag layout.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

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
  CHECK(c.planner.home_tcp_B == d.planner.home_tcp_B);
  CHECK(c.planner.home_height_m == d.planner.home_height_m);
  CHECK(c.sim.draw_arm == d.sim.draw_arm);
  CHECK(c.sim.plant.enabled == d.sim.plant.enabled);
  CHECK(c.sim.plant.torque_scale == d.sim.plant.torque_scale);
  CHECK(c.sim.plant.pull_in_rpm == d.sim.plant.pull_in_rpm);
  CHECK(c.sim.plant.payload.mass_kg == d.sim.plant.payload.mass_kg);
  CHECK(c.sim.physics_enabled == d.sim.physics_enabled);
}

TEST_CASE("Config: the rest pose point planner.home_tcp_B takes 2 numbers, the arm drawn by sim.draw_arm") {
  const AppConfig d = AppConfig::defaults();
  CHECK(d.planner.home_tcp_B.y() > d.planner.board.outer_size_m());  // beyond the board's far edge
  CHECK(d.sim.draw_arm);
  const AppConfig c = AppConfig::load(
      write_config("home.yaml", "planner:\n  home_tcp_B: [0.2, 0.45]\nsim:\n  draw_arm: false\n"));
  CHECK(c.planner.home_tcp_B.x() == doctest::Approx(0.2));
  CHECK(c.planner.home_tcp_B.y() == doctest::Approx(0.45));
  CHECK_FALSE(c.sim.draw_arm);
  const std::string three = write_config("home3.yaml", "planner:\n  home_tcp_B: [0.2, 0.45, 1]\n");
  CHECK(load_error(three).find("planner.home_tcp_B = 3 numbers") == 0);
  CHECK(load_error(three).find("must be 2 numbers") != std::string::npos);
  const std::string far = write_config("homefar.yaml", "planner:\n  home_tcp_B: [0.2, 4]\n");
  CHECK(load_error(far).find("within +-1 m") != std::string::npos);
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
        "--sim-board-offset '0.03,-0.02': 2 numbers, needs 3 (form: DX,DY [m],YAW [deg])");
  CHECK(offset_error("0.03,x,3") ==
        "--sim-board-offset '0.03,x,3': item 2 'x' is not a number (form: DX,DY [m],YAW [deg])");
  CHECK(offset_error("30,0,0") ==
        "--sim-board-offset '30,0,0': the shift must be within +-0.05 m in x and y (units are "
        "metres)");
  // The bound is what the hand-eye calibration is tested at (0.05 m, 5 deg): just beyond it
  // is refused, the bound itself is accepted.
  CHECK(offset_error("0.051,0,0") ==
        "--sim-board-offset '0.051,0,0': the shift must be within +-0.05 m in x and y (units are "
        "metres)");
  CHECK(offset_error("0,0,-5.1") == "--sim-board-offset '0,0,-5.1': the yaw must be within +-5 deg");
  CHECK(offset_error("0.05,-0.05,5").empty());
  const std::string path = write_config("offset_far.yaml", "sim:\n  board_offset_yaw_deg: 6\n");
  CHECK(load_error(path) == "sim.board_offset_yaw_deg = 6: must be in [-5, 5] deg");
  const std::string far_x = write_config("offset_far_x.yaml", "sim:\n  board_offset_x_m: 0.06\n");
  CHECK(load_error(far_x) == "sim.board_offset_x_m = 0.06: must be in [-0.05, 0.05] m");
}

TEST_CASE("Config: a board offset with a real arm or a real camera is refused, naming the device") {
  auto hw_error = [](bool real_arm, bool real_camera) -> std::string {
    AppConfig c = AppConfig::defaults();
    if (real_arm) c.arm.serial = "/dev/ttyACM0";
    if (real_camera) c.camera.source = "0";
    c.sim.board_offset_yaw_deg = 1;
    try {
      c.validate();
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  CHECK(hw_error(false, false).empty());
  CHECK(hw_error(true, false) ==
        "sim.board_offset: the real arm (arm.serial) works on the real board; the offset is for "
        "the simulation only (simulated arm and camera)");
  CHECK(hw_error(false, true) ==
        "sim.board_offset: the real camera (camera.source) looks on the real board; the offset "
        "is for the simulation only (simulated arm and camera)");
  CHECK(hw_error(true, true) ==
        "sim.board_offset: the real arm (arm.serial) and camera (camera.source) work on the real "
        "board; the offset is for the simulation only (simulated arm and camera)");
  AppConfig hw = AppConfig::defaults();
  hw.arm.serial = "/dev/ttyACM0";
  CHECK_NOTHROW(hw.validate());  // no offset: the real arm is fine
}

TEST_CASE("Config: a resumed game keeps its board offset, a different one is refused") {
  chessarm::app::SimSettings stored;
  stored.set_board_offset("0.03,-0.02,3");
  SUBCASE("none given: the stored one is taken") {
    chessarm::app::SimSettings s;
    s.resume_board_offset(stored.board_offset());
    CHECK(s.board_offset() == std::vector<double>{0.03, -0.02, 3.0});
  }
  SUBCASE("the same one given") {
    chessarm::app::SimSettings s = stored;
    s.resume_board_offset(stored.board_offset());
    CHECK(s.board_offset() == std::vector<double>{0.03, -0.02, 3.0});
  }
  SUBCASE("a record without one (older games): no offset") {
    chessarm::app::SimSettings s;
    s.resume_board_offset({});
    CHECK(s.board_offset() == std::vector<double>{0, 0, 0});
  }
  SUBCASE("a different one, or one on a game played without") {
    chessarm::app::SimSettings s;
    s.set_board_offset("0.03,-0.02,2");
    CHECK_THROWS_WITH_AS(s.resume_board_offset(stored.board_offset()),
                         "sim.board_offset 0.03,-0.02,2 differs from the game's 0.03,-0.02,3 "
                         "(the board cannot move in a resumed game; give the game's offset or "
                         "none)",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(s.resume_board_offset({}),
                         "sim.board_offset 0.03,-0.02,2 differs from the game's 0,0,0 (the board "
                         "cannot move in a resumed game; give the game's offset or none)",
                         std::invalid_argument);
  }
  SUBCASE("a malformed or out-of-bounds stored one") {
    chessarm::app::SimSettings s;
    CHECK_THROWS_WITH_AS(s.resume_board_offset({0.01, 0.02}),
                         "the game's set-up: sim_board_offset must be 3 numbers [x_m, y_m, yaw_deg]",
                         std::invalid_argument);
    CHECK_THROWS_WITH_AS(s.resume_board_offset({0, 0, 20}),
                         "the game's set-up: sim_board_offset: the yaw must be within +-5 deg",
                         std::invalid_argument);
  }
}

TEST_CASE("Config: camera.board_corners_px takes 8 pixel coordinates or none") {
  CHECK(AppConfig::defaults().camera.board_corners_px.empty());
  const AppConfig ok = AppConfig::load(write_config(
      "corners.yaml", "camera:\n  board_corners_px: [100, 700, 700, 700, 700, 100, 100, 100]\n"));
  CHECK(ok.camera.board_corners_px == std::vector<double>{100, 700, 700, 700, 700, 100, 100, 100});
  const std::string seven = write_config(
      "corners7.yaml", "camera:\n  board_corners_px: [100, 700, 700, 700, 700, 100, 100]\n");
  CHECK(load_error(seven).find("camera.board_corners_px: must have 8 numbers (x, y of the outer "
                               "corners of a1, h1, h8, a8 in raw pixels) or be empty, not 7") !=
        std::string::npos);
  const std::string word = write_config(
      "corners_word.yaml", "camera:\n  board_corners_px: [a1, 700, 700, 700, 700, 100, 100, 100]\n");
  CHECK(load_error(word).find("camera.board_corners_px") != std::string::npos);
}

TEST_CASE("Config: sim.plant reaches the emulator's plant options, bad values are refused by name") {
  const chessarm::arm::driver::PlantOptions nominal;
  const AppConfig d = AppConfig::defaults();
  CHECK(d.sim.plant.enabled == nominal.enabled);
  CHECK(d.sim.plant.torque_scale == nominal.torque_scale);
  CHECK(d.sim.plant.payload.mass_kg == nominal.payload.mass_kg);
  const AppConfig c = AppConfig::load(write_config(
      "plant.yaml", "sim:\n  plant:\n    enabled: true\n    torque_scale: 0.2\n    pull_in_rpm: 150\n"
                    "    gripper_kg: 0.2\n    piece_kg: 1.5\n"));
  CHECK(c.sim.plant.torque_scale == 0.2);
  CHECK(d.sim.plant.closed_payload.mass_kg == nominal.closed_payload.mass_kg);
  CHECK(c.sim.plant.closed_payload.mass_kg == 1.5);
  CHECK(c.sim.plant.closed_payload.p_EC == nominal.closed_payload.p_EC);
  CHECK(c.sim.plant.pull_in_rpm == 150);
  CHECK(c.sim.plant.payload.mass_kg == 0.2);
  // The mass changes, its point stays the plant's.
  CHECK(c.sim.plant.payload.p_EC == nominal.payload.p_EC);
  CHECK_FALSE(AppConfig::load(write_config("plant_off.yaml", "sim:\n  plant:\n    enabled: false\n"))
                  .sim.plant.enabled);
  auto plant_error = [](const char* name, const std::string& body) {
    return load_error(write_config(name, "sim:\n  plant:\n    " + body + "\n"));
  };
  CHECK(plant_error("plant_t0.yaml", "torque_scale: 0") ==
        "sim.plant.torque_scale = 0: must be in (0, 10] (a factor on every motor's pull-out "
        "torque; 1 = the datasheet motor)");
  CHECK(plant_error("plant_t11.yaml", "torque_scale: 11").find("sim.plant.torque_scale = 11: "
                                                                "must be in (0, 10]") == 0);
  CHECK(plant_error("plant_tinf.yaml", "torque_scale: .inf").find("sim.plant.torque_scale") == 0);
  CHECK(plant_error("plant_rpm.yaml", "pull_in_rpm: -5") ==
        "sim.plant.pull_in_rpm = -5: must be in (0, 3000] rpm at the motor");
  CHECK(plant_error("plant_kg.yaml", "gripper_kg: -0.1") ==
        "sim.plant.gripper_kg = -0.1: must be in [0, 10] kg (units are kilograms)");
  CHECK(plant_error("plant_g.yaml", "gripper_kg: 100").find("sim.plant.gripper_kg = 100") == 0);
  CHECK(plant_error("plant_piece.yaml", "piece_kg: -1") ==
        "sim.plant.piece_kg = -1: must be in [0, 10] kg (units are kilograms)");
  CHECK(plant_error("plant_piece_nan.yaml", "piece_kg: .nan").find("sim.plant.piece_kg = ") == 0);
  CHECK(plant_error("plant_held.yaml", "held_piece_kg: 1").find("unknown key 'sim.plant.held_piece_kg'") ==
        0);
  CHECK(plant_error("plant_type.yaml", "torque_scale: weak").find("sim.plant.torque_scale = 'weak'") ==
        0);
  CHECK(plant_error("plant_key.yaml", "torque: 0.5").find("unknown key 'sim.plant.torque'") == 0);
  // A real arm has real drives: a changed plant with arm.serial is refused, the default is not.
  AppConfig hw = AppConfig::defaults();
  hw.arm.serial = "/dev/ttyACM0";
  CHECK_NOTHROW(hw.validate());
  hw.sim.plant.torque_scale = 0.5;
  CHECK_THROWS_WITH_AS(hw.validate(),
                       "sim.plant: the real arm (arm.serial) has real drives and loads; the plant "
                       "is the simulated arm's (leave sim.plant at its defaults with arm.serial)",
                       std::invalid_argument);
  hw.sim.plant = nominal;
  hw.sim.plant.closed_payload.mass_kg = 1.0;
  CHECK_THROWS_AS(hw.validate(), std::invalid_argument);
}

TEST_CASE("Config: camera.board_grid is true or false and not with corners, camera.square_reader is auto, renderer or set") {
  const AppConfig d = AppConfig::defaults();
  CHECK_FALSE(d.camera.board_grid);
  CHECK(d.camera.square_reader == "auto");
  const AppConfig ok = AppConfig::load(
      write_config("grid.yaml", "camera:\n  board_grid: true\n  square_reader: set\n"));
  CHECK(ok.camera.board_grid);
  CHECK(ok.camera.square_reader == "set");
  CHECK(load_error(write_config("grid_word.yaml", "camera:\n  board_grid: maybe\n"))
            .find("camera.board_grid") != std::string::npos);
  CHECK(load_error(write_config("grid_both.yaml",
                                "camera:\n  board_grid: true\n  board_corners_px: [100, 700, "
                                "700, 700, 700, 100, 100, 100]\n"))
            .find("camera.board_grid = true: the board is either found (board_grid) or given "
                  "(board_corners_px), not both") != std::string::npos);
  CHECK(load_error(write_config("reader.yaml", "camera:\n  square_reader: learned\n"))
            .find("camera.square_reader = 'learned': must be auto, renderer or set") !=
        std::string::npos);
}

TEST_CASE("Config: sim.physics switches the world to physics, and a bad body or friction is refused by name") {
  const AppConfig d = AppConfig::defaults();
  CHECK(d.sim.physics_enabled);
  CHECK(chessarm::app::sim_physics_config(d).has_value());
  const AppConfig off =
      AppConfig::load(write_config("physics_off.yaml", "sim:\n  physics:\n    enabled: false\n"));
  CHECK_FALSE(chessarm::app::sim_physics_config(off).has_value());
  const std::string on = write_config(
      "physics_on.yaml",
      "sim:\n  physics:\n    enabled: true\n    friction_felt: 0.4\n    piece_mass_kg: {king: 0.03}\n");
  const AppConfig c = AppConfig::load(on);
  const auto p = chessarm::app::sim_physics_config(c);
  REQUIRE(p.has_value());
  CHECK(p->friction_felt == doctest::Approx(0.4));
  CHECK(p->piece_mass_kg[5] == doctest::Approx(0.03));
  CHECK(p->piece_mass_kg[0] == doctest::Approx(d.sim.physics.piece_mass_kg[0]));
  // The fingers are the planner's gripper.
  CHECK(p->fingers.length_m == doctest::Approx(c.planner.gripper.finger_length_m));
  CHECK(p->fingers.max_opening_m == doctest::Approx(c.planner.gripper.max_opening_m));
  // Checked whether or not physics is on.
  CHECK(load_error(write_config("physics_mu0.yaml", "sim:\n  physics:\n    friction_finger: 0\n")) ==
        "sim.physics.friction_finger = 0: must be > 0 and finite");
  CHECK(load_error(write_config("physics_pawn.yaml",
                                "sim:\n  physics:\n    piece_mass_kg: {pawn: -0.01}\n")) ==
        "sim.physics.piece_mass_kg.pawn = -0.01: must be > 0 and finite");
  // Narrower than the open jaws (the planner's rule) but wider than the rook's 25 mm base.
  CHECK(load_error(write_config("physics_body.yaml",
                                "board:\n  pieces: {rook: {grasp_diameter_m: 0.027}}\n")) ==
        "board.pieces.rook.grasp_diameter_m = 0.027: gives no valid body: the stem must stand on "
        "the base (at most base_diameter_m = 0.025)");
  CHECK(load_error(write_config("physics_key.yaml", "sim:\n  physics:\n    frction_felt: 0.3\n"))
            .find("frction_felt") != std::string::npos);
}
