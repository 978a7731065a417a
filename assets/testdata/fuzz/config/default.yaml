# chessarm play: every configuration key with its default. Units are in the key names
# (_m metres, _ms milliseconds); a key that is not listed here is an error.
game:
  person_color: white        # white | black
  game_dir: ""               # "" = games/<date-time>; hand_eye.yaml is looked for beside it
  max_plies: 400
  resign_cp: 0               # > 0: the arm resigns below -resign_cp for resign_moves moves
  resign_moves: 3
  confirm: false             # ask the person to confirm each move read by the camera
  opponent: engine           # simulated person: engine | script | stdin
  script: ""                 # moves file for opponent: script (SAN or UCI, one person move each)
  opponent_skill: 20         # Stockfish Skill Level of the simulated person (< 20 is not reproducible)
  opponent_nodes: 300        # node budget per move of the simulated person (it weakens the person)
  think_frames: 2            # frames the simulated person thinks before reaching for a piece
engine:
  path: stockfish            # path or name ($PATH, then /usr/games)
  elo: 0                     # 0 = full strength, else UCI_Elo or Skill Level
  movetime_ms: 200           # per move, unless nodes > 0
  nodes: 0                   # > 0: fixed node budget, ucinewgame per move (reproducible games)
  options: {}                # extra UCI options, e.g. {Hash: 64, Threads: 1}
arm:
  serial: ""                 # "" = simulated arm (firmware emulator on a pty); else /dev/ttyACM0
  gripper_serial: ""         # the gripper Nano, e.g. /dev/ttyUSB0
  protocol: ros-2.1          # ros-2.1 | annin-6
  model: mk3                 # mk1 | mk2 | mk3
  baud: 0                    # 0 = the protocol's default
  speed: 3.0                 # simulation: simulated seconds per wall second
  calibrate: false           # limit-switch calibration at start-up
camera:
  source: ""                 # "" = simulated camera; else a device index ("0"), a URL, or a
                             #   recorded video file / image folder played as the camera
  calibration: assets/cameras/sim_1280x720.yaml
  hand_eye: ""               # X_RC from `chessarm calibrate hand-eye`; "" = beside game_dir
  board_corners_px: []       # [x1, y1, ..., x4, y4]: raw px of the outer corners of a1, h1, h8,
                             #   a8 (fixed camera, no tags: squares read by a model of the set
                             #   learned from the start position; docs/play.md)
hand_eye:
  tag_mount:                 # the calibration tag plate in the gripper, X_GT (docs/play.md)
    preset: paddle           # paddle: gripped by one edge, plate plane along the tool axis;
                             #   flat: across the tool axis, face toward the flange (hidden
                             #   by the wrist from a camera above the board)
    xyz_m: []                # [x, y, z]: the tag centre in the tool frame G, instead of the preset's
    rpy_deg: []              # [roll, pitch, yaw]: R_GT = Rz(yaw) Ry(pitch) Rx(roll), instead of the preset's
sim:
  seed: 1
  noise_sigma: 2.0           # sensor noise [grey levels]
  light_intensity: 1.0
  light_dir_B: [-0.3, -0.4, 1.0]
  placement_noise_m: 0.002   # how carelessly the simulated person puts pieces down
  draw_arm: true             # the play camera draws the arm (false: the arm is invisible to it)
  camera_eye_B: [0.195, 0.115, 0.80]     # true camera position in the nominal board frame [m]
  camera_target_B: [0.195, 0.195, 0.0]   # the point it looks at [m]
  board_offset_x_m: 0.0      # the true board off planner.board_pose (centre shift along the
  board_offset_y_m: 0.0      #   nominal board axes, |d| <= 0.05 m; yaw about the centre,
  board_offset_yaw_deg: 0.0  #   |yaw| <= 5 deg), as a board placed by hand is
  plant:                     # the simulated arm's steppers against its dynamics (docs/arm_driver.md
    enabled: true            #   "Plant: lost steps"); false: every step is followed
    torque_scale: 1.0        # x every motor's pull-out torque, (0, 10]; < 1 = weaker drives
    pull_in_rpm: 200.0       # motor speed up to which a slipped rotor pulls back in, (0, 3000]
    gripper_kg: 0.10         # on the flange, 23.5 mm beyond it, [0, 10]
    piece_kg: 0.06           # while the jaws hold a piece, at the fingertips (64.2 mm), [0, 10]
  physics:                   # the world under Bullet physics (docs/sim_physics.md)
    enabled: true            # false: geometric grasp and landing rules
    grasp_squeeze_m: 0.002   # a grasp commands the jaws this much narrower than the piece
    step_s: 0.004166666666666667   # 1/240 s, at most
    solver_iterations: 100
    piece_mass_kg: {pawn: 0.010, knight: 0.014, bishop: 0.013, rook: 0.014, queen: 0.020, king: 0.024}
    base_mass_fraction: 0.5  # share of the mass in the weighted base
    friction_felt: 0.35      # felt base on the board
    friction_finger: 0.5     # finger pad on a piece
    friction_piece: 0.3      # piece on piece
    restitution: 0.1
    rolling_friction: 0.002
    grip_force_n: 8.0        # servo force limit per finger (estimate)
    grip_saturation_m: 0.0004  # jaw error at which the servo reaches it (one servo degree)
    jaw_speed_m_s: 0.05
    finger_mass_kg: 0.010
board:
  square_size_m: 0.040
  border_width_m: 0.035
  thickness_m: 0.012
  tag_size_m: 0.025
  tag_family: tag36h11
  # tags: [{id: 0, size_m: 0.025, x_m: 0.0175, y_m: 0.0175, yaw_deg: 0}, ...]
  #   an explicit tag layout in the board frame B (tag centres); default: ids 0-7 at the
  #   corners and edge midpoints of the border, tag_size_m each
  # pieces: {pawn: {height_m: ..., grasp_height_m: ..., base_diameter_m: ..., grasp_diameter_m: ...}, ...}
planner:
  board_pose: {x_centre_m: 0.40, y_offset_m: -0.03}  # board centre in front of J1 / to its left
  transit_margin_m: 0.02
  finger_clearance_m: 0.004
  blend_radius_rad: 0.15
  home_height_m: 0.20        # rest pose: TCP this high above home_tcp_B
  home_tcp_B: [0.195, 0.43]  # [x, y] in B [m]: 4 cm beyond rank 8's edge, out of the camera's view
