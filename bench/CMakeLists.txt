# Google Benchmark programs (built with -DCHESSARM_BENCH=ON). One chessarm_add_bench() per
# program; CI smoke-runs each with --benchmark_min_time=0.001 (.ci/run).
# arm-dyn: generated vs recursive vs KDL dynamics and FK of the AR4 (docs/arm_dynamics.md), and
# derivatives, forward dynamics, Jacobian and batch (arm_dynamics_more.cpp);
# ar4_mk3_libm is the same generated code with std::sin/std::cos, to show what trig costs;
# ar4_mk3_base the same without the x86-64-v3 (FMA) clones, to show what those give.
chessarm_generate_dynamics_sources(_ar4_libm_cpp _ar4_libm_hpp NAMESPACE ar4_mk3_libm
  ROBOT ar4-mk3 OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated LIBM_TRIG)
chessarm_generate_dynamics_sources(_ar4_base_cpp _ar4_base_hpp NAMESPACE ar4_mk3_base
  ROBOT ar4-mk3 OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated NO_CLONES)
# ar4_mk3_pruned: the same AR4 with --prune-inertia 1e-6 (docs/arm_dynamics.md "Pruning
# negligible inertial terms"), next to the exact one.
chessarm_generate_dynamics_sources(_ar4_pruned_cpp _ar4_pruned_hpp NAMESPACE ar4_mk3_pruned
  ROBOT ar4-mk3 OUTPUT_DIR ${PROJECT_BINARY_DIR}/generated PRUNE_INERTIA 1e-6)
# The UR5e-like and Panda-like arms of assets/robots/ (bench/arm_dynamics_arms.cpp), generated
# with the same CMake function find_package(chessarm) users call.
chessarm_generate_dynamics(bench_ur5e_dynamics NAMESPACE bench_ur5e
  URDF ${PROJECT_SOURCE_DIR}/assets/robots/ur5e_dh.urdf TIP flange)
chessarm_generate_dynamics(bench_panda_dynamics NAMESPACE bench_panda
  URDF ${PROJECT_SOURCE_DIR}/assets/robots/panda_dh.urdf TIP flange)
chessarm_add_bench(arm_dynamics
  SOURCES arm_dynamics.cpp arm_dynamics_arms.cpp arm_dynamics_more.cpp
          ${PROJECT_SOURCE_DIR}/tests/arm/dynamics_kdl.cpp
          ${_ar4_libm_cpp} ${_ar4_libm_hpp} ${_ar4_base_cpp} ${_ar4_base_hpp}
          ${_ar4_pruned_cpp} ${_ar4_pruned_hpp}
  DEPS chessarm::arm chessarm::arm_generated bench_ur5e_dynamics bench_panda_dynamics orocos-kdl
       urdfdom::urdfdom_model)
target_include_directories(bench_arm_dynamics PRIVATE ${PROJECT_SOURCE_DIR}/tests/arm
                                                      ${PROJECT_BINARY_DIR}/generated)
# engine: bridge overhead per `go depth 1` and cold start to readyok against stockfish (docs/engine.md).
chessarm_add_bench(engine_bridge SOURCES engine_bridge.cpp DEPS chessarm::engine chessarm::board)
# board: perft vs Stockfish go perft on CPW positions, same run (docs/board.md).
chessarm_add_bench(board_perft SOURCES board_perft.cpp DEPS chessarm::board)
# planner: planning time per move over a full game and arm time per plain move (docs/planner.md).
chessarm_add_bench(planner_plan SOURCES planner_plan.cpp DEPS chessarm::planner chessarm::board)
# arm-driver: pty round trip, streamer cycle and achieved set-point rate vs the emulator (docs/arm_driver.md).
chessarm_add_bench(arm_driver SOURCES arm_driver.cpp DEPS chessarm::arm chessarm::arm_emulator)
# The emulator's substep hook (arm/src/driver/emulator_test_access.hpp, not installed).
target_include_directories(bench_arm_driver PRIVATE ${PROJECT_SOURCE_DIR}/arm/src)
# vision-render: simulated camera frame time, 1280x720 (docs/vision_render.md).
chessarm_add_bench(vision_render SOURCES vision_render.cpp DEPS chessarm::vision chessarm::board)
# play-camera: the play loop's simulated frame with and without the arm, the arm-in-view check
# (docs/play.md "The arm in the play camera").
chessarm_add_bench(play_camera SOURCES play_camera.cpp DEPS chessarm_app)
# arm-kin: AR4 FK and IK (analytic all branches, LM, BFGS) vs KDL FK and LMA (docs/arm_kinematics.md).
chessarm_add_bench(arm_kinematics SOURCES arm_kinematics.cpp DEPS chessarm::arm orocos-kdl)
# vision-perception: locate + classify on 1280x720 renders, decimation sweep, move-detection
# accuracy over the replays and a generated set (docs/vision_perception.md).
chessarm_add_bench(vision_perception SOURCES vision_perception.cpp DEPS chessarm::vision chessarm::board)
# vision-lying: find_lying_pieces per frame next to observe_squares, play camera, start position
# and a middlegame (docs/vision_perception.md).
chessarm_add_bench(vision_lying SOURCES vision_lying.cpp DEPS chessarm::vision chessarm::board)
# vision-locate: board location per 1280x720 frame -- tags vs the grid finder vs given corners,
# and the grid finder on a real phone photo (docs/vision_perception.md "Board location").
chessarm_add_bench(vision_locate SOURCES vision_locate.cpp DEPS chessarm::vision chessarm::board)
# vision-set-model: SetModel classify, corners + classify and tags + classify per 1280x720
# frame next to observe_squares, and classify on a real phone photo (docs/vision_perception.md
# "Real sets").
chessarm_add_bench(vision_set_model SOURCES vision_set_model.cpp DEPS chessarm::vision chessarm::board)
# sim: grasp success, slip-free carry acceleration, placement error, physics step cost and
# real-time factor of the simulated world (docs/sim_physics.md).
chessarm_add_bench(sim_physics SOURCES sim_physics.cpp DEPS chessarm::sim chessarm::board)
# web-view: LiveState's cost per event on the play loop's thread, the reader's JSON and JPEG,
# the page's weight; with CHESSARM_BENCH_GAME=1 game wall time with and without --web
# (docs/play.md "Web view").
chessarm_add_bench(web_view SOURCES web_view.cpp web_view_game.cpp DEPS chessarm_app)
# web_view_game.cpp runs the real binary (only with CHESSARM_BENCH_GAME=1).
target_compile_definitions(bench_web_view PRIVATE CHESSARM_EXE="$<TARGET_FILE:chessarm>")
target_include_directories(bench_web_view PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
add_dependencies(bench_web_view chessarm)
