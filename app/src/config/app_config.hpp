#pragma once
/// The typed configuration tree of `chessarm play` (DESIGN.md "Config"): one struct per
/// concern, each with its defaults; read from YAML here in `app` only. Unknown keys are
/// errors naming the key and the file. `assets/config/default.yaml` lists every key.

#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "chessarm/arm/driver/emulator_plant.hpp"
#include "chessarm/board/geometry.hpp"
#include "chessarm/planner/planner.hpp"
#include "chessarm/sim/physics_config.hpp"

namespace chessarm::app {

struct GameSettings {
  std::string person_color = "white";  ///< "white" or "black"
  /// "" = games/<date-time> for a new game, the newest folder in games/ for --resume.
  std::string game_dir;
  int max_plies = 400;                  ///< safety stop of a runaway game
  /// The arm's engine resigns when its score stays below -resign_cp for resign_moves of its
  /// moves; 0 = never resign.
  int resign_cp = 0;
  int resign_moves = 3;
  bool confirm = false;                 ///< ask the person to confirm each read move
  /// Who plays the person's side in simulation: "engine", "script", "stdin".
  std::string opponent = "engine";
  std::string script;                   ///< moves file for opponent "script"
  /// Stockfish Skill Level (0..20) of the simulated person. Below 20 Stockfish picks among
  /// weaker moves with a clock-seeded random generator, so games are not reproducible; the
  /// default weakens the person with a small node budget instead.
  int opponent_skill = 20;
  int opponent_nodes = 300;             ///< node limit per move of the simulated person
  /// Frames the simulated person "thinks" (no hand in view) before reaching for a piece.
  int think_frames = 2;
};

struct EngineSettings {
  std::string path = "stockfish";
  int elo = 0;            ///< 0 = full strength, else UCI_Elo / Skill Level mapping
  int movetime_ms = 200;  ///< per move, unless nodes > 0
  long long nodes = 0;    ///< > 0: fixed node budget and ucinewgame per move (deterministic)
  std::map<std::string, std::string> options;  ///< extra UCI options (Hash, Threads, ...)
};

struct ArmSettings {
  std::string serial;          ///< "" = simulated arm (firmware emulator on a pty)
  std::string gripper_serial;  ///< Nano device; "" = the emulator's (sim) or none (hardware)
  std::string protocol = "ros-2.1";
  std::string model = "mk3";
  int baud = 0;
  double speed = 3.0;          ///< simulation: simulated seconds per wall second
  bool calibrate = false;      ///< run the limit-switch calibration at start-up
};

struct CameraSettings {
  /// "" = simulated camera; an index ("0") or URL = real camera; an existing video file or
  /// image folder = a recording played as the camera.
  std::string source;
  std::string calibration = "assets/cameras/sim_1280x720.yaml";
  /// X_RC (camera in robot base) from `chessarm calibrate hand-eye`; "" = <game_dir>/../
  /// hand_eye.yaml. In simulation a missing file is produced by a simulated calibration.
  std::string hand_eye;
  /// The board without tags: raw pixels x1, y1, ..., x4, y4 of the outer corners of a1, h1,
  /// h8, a8 (the camera is fixed). Empty = AprilTags. With corners no intrinsics or hand-eye
  /// calibration are used: the arm takes the board where planner.board_pose puts it.
  std::vector<double> board_corners_px;
  /// The board without tags, found by the program: the 8x8 grid located once in the first
  /// frame (vision::find_grid; a1 told by the start position's pieces), then as with
  /// board_corners_px (the camera is fixed). Exclusive with board_corners_px.
  bool board_grid = false;
  /// How the squares of a tag-located board are read: "renderer" (the classifier tuned to the
  /// simulated set, vision/squares.hpp), "set" (vision::SetModel, learned from the start
  /// position and every confirmed one: a real set with tags), or "auto": renderer for the
  /// simulated camera, set for any other camera.source. Without tags it is always "set".
  std::string square_reader = "auto";
};

/// `chessarm calibrate hand-eye` (and play's simulated calibration): where the tag plate sits
/// in the gripper, X_GT (app/src/play/hand_eye_flow.hpp, docs/play.md).
struct HandEyeSettings {
  /// "paddle" (gripped by one edge, the plate plane containing the tool axis, printed face
  /// along -y_G) or "flat" (across the tool axis, face toward the flange: the wrist hides it
  /// from a camera above the board).
  std::string tag_mount = "paddle";
  /// Overrides of the preset: the tag centre in the tool frame G [m] (3 numbers, each within
  /// kMaxOffsetM) ...
  std::vector<double> tag_mount_xyz_m;
  /// ... and its rotation R_GT = Rz(yaw) Ry(pitch) Rx(roll), [roll, pitch, yaw] [deg].
  std::vector<double> tag_mount_rpy_deg;
  static constexpr double kMaxOffsetM = 0.25;
};

struct SimSettings {
  unsigned seed = 1;
  /// The simulated world under Bullet physics (`sim.physics.enabled`; docs/sim_physics.md);
  /// false: the geometric grasp and landing rules.
  bool physics_enabled = true;
  /// `sim.physics.*`: masses, frictions, servo force, step; its fingers are planner.gripper's
  /// (sim_physics_config()).
  sim::PhysicsConfig physics;
  /// On the physical world a grasp commands the jaws this much narrower than the piece
  /// (`sim.physics.grasp_squeeze_m`, inner opening [m]): a hobby servo presses only as hard as
  /// its position error. 2 mm = 1 mm per jaw, 2.5 servo degrees (ar4.md §4: 35 deg for 14 mm).
  double grasp_squeeze_m = 0.002;
  double noise_sigma = 2.0;        ///< sensor noise [grey levels]
  double light_intensity = 1.0;
  std::vector<double> light_dir_B = {-0.3, -0.4, 1.0};
  double placement_noise_m = 0.002;  ///< how carelessly the simulated person places pieces
  /// The simulated play camera draws the arm at its true joint state (it hides what is behind
  /// it); false: the arm is invisible to it (docs/play.md "The arm in the play camera").
  bool draw_arm = true;
  /// True camera pose: eye and target in the NOMINAL board frame (planner.board_pose) [m]; the
  /// camera stays there when the board is offset. The default looks down from 0.80 m, 0.08 m
  /// in front of the board centre: steep enough that no square hides behind a king or queen
  /// (docs/vision_perception.md); vision::default_camera_pose() is more oblique.
  std::vector<double> camera_eye_B = {0.195, 0.115, 0.80};
  std::vector<double> camera_target_B = {0.195, 0.195, 0.0};
  /// The TRUE board pose off the nominal one, as a board placed by hand is: the board centre
  /// moved by (x, y) along the nominal board axes [m] and turned by yaw about its vertical
  /// [deg] (sim_board_pose_true). Only the simulated world and camera use it; the program
  /// knows the nominal pose and what its camera measures.
  double board_offset_x_m = 0.0;
  double board_offset_y_m = 0.0;
  double board_offset_yaw_deg = 0.0;
  /// The simulated arm's steppers against its dynamics (docs/arm_driver.md "Plant: lost
  /// steps"), keys sim.plant.{enabled, torque_scale, pull_in_rpm, gripper_kg, piece_kg}: weaker
  /// drives (torque_scale < 1), a heavier gripper or a heavier held piece than the planner
  /// assumes (planner.torque) make a motion lose steps in simulation; the gripper's mass stays
  /// at the plant's point, 23.5 mm beyond the flange, the piece's (closed_payload, default
  /// 0.06 kg) at the fingertips, 64.2 mm, carried from every grasp the planner commands to its
  /// release (holding_servo_deg, set from planner.board by ArmLink::open). Only the firmware
  /// emulator uses it: with a real arm (arm.serial) a value other than the default is refused.
  arm::driver::PlantOptions plant;
  static constexpr double kMaxPlantTorqueScale = 10.0;
  static constexpr double kMaxPlantPullInRpm = 3000.0;
  static constexpr double kMaxPlantMassKg = 10.0;
  /// Bounds of |x|, |y| [m] and |yaw| [deg]: what the tests exercise (hand-eye calibration at
  /// the corner 0.05, 0.05, 5 deg). The hand-eye calibration plans against the NOMINAL board,
  /// so its poses must clear the pieces wherever the board may be within these bounds
  /// (docs/play.md, the simulated board offset).
  static constexpr double kMaxBoardOffsetM = 0.05;
  static constexpr double kMaxBoardOffsetYawDeg = 5.0;
  /// Sets the board offset from "DX,DY,YAW_DEG" [m, m, deg] (the --sim-board-offset option).
  /// @throws std::invalid_argument naming the option, the text and the rule broken.
  void set_board_offset(const std::string& text);
  /// The offset as a game's set-up stores it: [x_m, y_m, yaw_deg].
  std::vector<double> board_offset() const;
  /// On `play --resume`: the offset stored in the game's set-up (`stored`, as board_offset();
  /// empty for a record without one: no offset). A zero offset here (none given) takes the
  /// stored one, so the simulated world is rebuilt where the game was played.
  /// @throws std::invalid_argument when a non-zero offset here differs from the stored one,
  /// or the stored one is malformed or out of bounds (both named).
  void resume_board_offset(const std::vector<double>& stored);
};

struct AppConfig {
  GameSettings game;
  EngineSettings engine;
  ArmSettings arm;
  CameraSettings camera;
  HandEyeSettings hand_eye;
  SimSettings sim;
  planner::PlannerConfig planner = planner::default_planner_config();

  /// Reads `path` over the defaults. @throws std::invalid_argument naming key and file.
  static AppConfig load(const std::string& path);
  /// Defaults only (no file).
  static AppConfig defaults();
  /// Cross-field checks (also validates the planner config and board geometry).
  void validate() const;
};

/// The simulated world's TRUE board pose X_RB_true = X_RB_nominal X_BnBt [m]: the nominal
/// planner.X_RB moved by config.sim's board offset (X_BnBt = T(c + d) Rz(yaw) T(-c), c the
/// board centre, d the offset, both in the nominal board frame Bn).
Eigen::Isometry3d sim_board_pose_true(const AppConfig& config);
/// The simulated world's physics: sim.physics with the fingers of planner.gripper; nullopt
/// when sim.physics.enabled is false (the rule world).
std::optional<sim::PhysicsConfig> sim_physics_config(const AppConfig& config);

/// Resolves a path from the config: absolute stays, relative is tried against the current
/// folder, then the source tree's folder, then the installed data folder.
std::string resolve_data_path(const std::string& path);

}  // namespace chessarm::app
