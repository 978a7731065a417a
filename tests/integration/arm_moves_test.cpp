// The arm plays every special move in simulated games through the real `chessarm` binary: the
// firmware emulator on a pty, the rendered camera, the real planner and vision. The arm's
// moves come from a scripted UCI peer (tests/integration/scripted_uci.cpp) so that the game
// contains them; the person's from --opponent script. After every arm move the camera must
// confirm the new position, or the game stops with an error (exit 1).
// Also: `--show DIR` output and the terminal view.
#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <sys/stat.h>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/position.hpp"
#include "chessarm/vision/camera_model.hpp"
#include "cli_run.hpp"
#include "config/app_config.hpp"
#include "play/camera_source.hpp"

namespace fs = std::filesystem;
using cli_run::Run;

namespace {

Run chessarm(const std::vector<std::string>& args, const fs::path& dir, const std::string& tag) {
  return cli_run::run(CHESSARM_EXE, args, dir, tag);
}

fs::path hand_eye_file() { return cli_run::shared_hand_eye_file(CHESSARM_EXE); }

struct Game {
  std::string fen;                  // "" = the initial position; read as Chess960 with --chess960
  std::string person_color;         // white | black
  std::vector<std::string> plies;   // every ply, UCI, both sides
};

struct Played {
  Run run;
  fs::path game;
  std::vector<nlohmann::json> journal;
};

chessarm::board::Variant variant_of(const std::vector<std::string>& play_args) {
  for (const auto& a : play_args) {
    if (a == "--chess960") return chessarm::board::Variant::kChess960;
  }
  return chessarm::board::Variant::kStandard;
}

Played play(const std::string& name, const Game& g, std::vector<std::string> extra = {}) {
  const fs::path d = cli_run::scratch(name);
  fs::copy_file(hand_eye_file(), d / "hand_eye.yaml");
  const fs::path engine = cli_run::scripted_engine(d, SCRIPTED_UCI_EXE, g.plies);
  // The person's moves are every other ply, starting with the first when the person moves
  // first.
  bool person_first = g.person_color == "white";
  if (!g.fen.empty()) {
    auto p = chessarm::board::Position::from_fen(g.fen, variant_of(extra));
    REQUIRE(p);
    person_first = (p->side_to_move() == chessarm::board::Color::kWhite) == (g.person_color == "white");
  }
  {
    std::ofstream s(d / "person.txt");
    for (std::size_t i = person_first ? 0 : 1; i < g.plies.size(); i += 2) s << g.plies[i] << "\n";
  }
  std::vector<std::string> args = {"play", "--game-dir", (d / "game").string(), "--engine",
                                   engine.string(), "--opponent", "script", "--script",
                                   (d / "person.txt").string(), "--color", g.person_color,
                                   "--speed", "3", "--max-plies",
                                   std::to_string(g.plies.size())};
  if (!g.fen.empty()) {
    args.emplace_back("--fen");
    args.push_back(g.fen);
  }
  args.insert(args.end(), extra.begin(), extra.end());
  Played out{chessarm(args, d, "play"), d / "game", {}};
  out.journal = cli_run::journal(out.game);
  return out;
}

// The journal holds exactly the scripted plies, by the expected side, and every arm ply was
// confirmed by the camera the first time (no board fix was needed).
void check_game(const Played& p, const Game& g,
                chessarm::board::Variant variant = chessarm::board::Variant::kStandard) {
  INFO(p.run.out << p.run.err);
  REQUIRE(p.run.exit_code == 5);  // stopped at --max-plies = the script's length
  REQUIRE(p.journal.size() == g.plies.size());
  auto pos = g.fen.empty() ? chessarm::board::Position::start()
                           : *chessarm::board::Position::from_fen(g.fen, variant);
  for (std::size_t i = 0; i < g.plies.size(); ++i) {
    CAPTURE(i);
    const auto& e = p.journal[i];
    CHECK(e.at("uci") == g.plies[i]);
    const bool person = (pos.side_to_move() == chessarm::board::Color::kWhite) ==
                        (g.person_color == "white");
    CHECK(e.at("by") == (person ? "person" : "arm"));
    auto m = chessarm::board::parse_uci(pos, g.plies[i]);
    REQUIRE(m);
    pos = pos.play(*m);
    CHECK(e.at("fen_after") == pos.to_fen());
    if (!person) CHECK_FALSE(e.at("diagnostics").contains("board_fixes"));
  }
  CHECK(p.run.out.find("does not show the position") == std::string::npos);
}

}  // namespace

TEST_SUITE("slow") {
TEST_CASE("Play: the arm plays en passant, a capture, both castlings and a promotion from the reserve") {
  SUBCASE("as black: en passant, kingside castling, a capture with check") {
    const Game g{"4k2r/p7/8/8/3p4/8/4PP2/1N2K3 w k - 0 1", "white",
                 {"e2e4", "d4e3", "b1c3", "e8g8", "c3d5", "e3f2"}};
    const Played p = play("arm_black", g);
    check_game(p, g);
    REQUIRE(p.journal.size() == 6);
    // d4xe3 e.p.: the pawn taken on e4 (not on the destination square) went to the tray.
    const auto& ep = p.journal[1].at("diagnostics");
    REQUIRE(ep.at("tray").size() == 1);
    CHECK(ep.at("tray")[0].at("piece") == "P");
    // e3xf2+: a second white pawn in the next tray slot.
    const auto& cap = p.journal[5].at("diagnostics");
    REQUIRE(cap.at("tray").size() == 1);
    CHECK(cap.at("tray")[0].at("piece") == "P");
    CHECK(cap.at("tray")[0].at("slot") != ep.at("tray")[0].at("slot"));
    CHECK(p.journal[3].at("san") == "O-O");
    CHECK(p.journal[5].at("san") == "exf2+");
  }
  SUBCASE("as white: queenside castling, a promotion with the queen from the reserve") {
    const Game g{"7k/1P5p/8/8/8/8/8/R3K3 w Q - 0 1", "black",
                 {"e1c1", "h7h6", "b7b8q", "h8h7"}};
    const Played p = play("arm_white", g);
    check_game(p, g);
    REQUIRE(p.journal.size() == 4);
    CHECK(p.journal[0].at("san") == "O-O-O");
    CHECK(p.journal[2].at("san") == "b8=Q+");
    const auto& promo = p.journal[2].at("diagnostics");
    // The pawn went to the tray, the queen came from a reserve slot; nobody was asked to help.
    REQUIRE(promo.at("tray").size() == 1);
    CHECK(promo.at("tray")[0].at("piece") == "P");
    CHECK(promo.contains("reserve_slot"));
    CHECK(p.run.out.find("please:") == std::string::npos);
  }
  SUBCASE("Chess960 (start position 404): both sides castle with the king standing still") {
    // RBBQNNKR: king g1, rooks a1 and h1. Castling kingside (king takes rook, g1h1) leaves
    // the king on g1 and moves only the rook h1 -> f1: the camera sees one piece move, and the
    // planner plans one transfer.
    const Game g{"rbbqnnkr/pppppppp/8/8/8/8/PPPPPPPP/RBBQNNKR w KQkq - 0 1", "white",
                 {"f1g3", "f8g6", "g1h1", "g8h8"}};
    // The person sets b1's bishop and e1's knight up on each other's squares first: the start-up
    // check refuses the order and the simulated person fixes it.
    const Played p = play("arm_chess960", g, {"--chess960", "--inject", "setup-swap@1"});
    check_game(p, g, chessarm::board::Variant::kChess960);
    CHECK(p.run.out.find("does not show the start position (pieces in another order: b1 expected "
                         "B seen N, e1 expected N seen B)") != std::string::npos);
    REQUIRE(p.journal.size() == 4);
    CHECK(p.journal[2].at("san") == "O-O");
    CHECK(p.journal[3].at("san") == "O-O");
    CHECK(p.journal[3].at("fen_after") == "rbbqnrk1/pppppppp/6n1/8/8/6N1/PPPPPPPP/RBBQNRK1 w - - 4 3");
    const std::string pgn = cli_run::slurp(p.game / "game.pgn");
    CHECK(pgn.find("[Variant \"Chess960\"]") != std::string::npos);
    CHECK(pgn.find("O-O O-O") != std::string::npos);
  }
}

TEST_CASE("Play: --show writes the annotated camera frame, the arm's path and a joint plot per ply") {
  const Game g{"", "white", {"e2e4", "e7e5"}};
  const fs::path show = cli_run::scratch("show_dir");
  const Played p = play("show", g, {"--show", show.string()});
  check_game(p, g);
  // The terminal view: the board after each ply (e4 pawn, then e5 pawn) and the moves.
  CHECK(p.run.out.find("    a b c d e f g h") != std::string::npos);
  CHECK(p.run.out.find("  4 . . . . P . . .") != std::string::npos);
  CHECK(p.run.out.find("  5 . . . . p . . .") != std::string::npos);
  CHECK(p.run.out.find("person 1. e4") != std::string::npos);
  CHECK(p.run.out.find("arm    1... e5") != std::string::npos);

  const cv::Mat cam1 = cv::imread((show / "ply_001_camera.png").string());
  const cv::Mat cam2 = cv::imread((show / "ply_002_camera.png").string());
  const cv::Mat path = cv::imread((show / "ply_002_path.png").string());
  const cv::Mat joints = cv::imread((show / "ply_002_joints.png").string());
  REQUIRE_FALSE(cam1.empty());
  REQUIRE_FALSE(cam2.empty());
  REQUIRE_FALSE(path.empty());
  REQUIRE_FALSE(joints.empty());
  CHECK_FALSE(fs::exists(show / "ply_001_path.png"));  // the person's ply has no arm path
  for (const cv::Mat* m : {&cam1, &cam2, &path}) {
    CHECK(m->cols == 1280);
    CHECK(m->rows == 720);
  }
  CHECK(joints.cols == 1200);
  CHECK(joints.rows == 700);

  // Where the squares are in the image: the simulated camera's true pose and lens.
  const chessarm::app::AppConfig cfg = chessarm::app::AppConfig::defaults();
  auto cam = chessarm::vision::CameraModel::load(chessarm::app::resolve_data_path(cfg.camera.calibration));
  REQUIRE(cam);
  const Eigen::Isometry3d X_CB = chessarm::app::sim_camera_pose(cfg);
  auto pixel = [&](const char* square) {
    const auto c = cfg.planner.board.p_BS(*chessarm::board::Square::parse(square));
    auto uv = cam->project(X_CB, Eigen::Vector3d(c.x, c.y, 0));
    REQUIRE(uv);
    return cv::Point(static_cast<int>(uv->x()), static_cast<int>(uv->y()));
  };
  auto count_near = [](const cv::Mat& img, cv::Point at, int radius, auto pred) {
    int n = 0;
    for (int v = std::max(0, at.y - radius); v <= std::min(img.rows - 1, at.y + radius); ++v) {
      for (int u = std::max(0, at.x - radius); u <= std::min(img.cols - 1, at.x + radius); ++u) {
        n += pred(img.at<cv::Vec3b>(v, u)) ? 1 : 0;
      }
    }
    return n;
  };
  // The planned TCP path (pure green, 2 px) passes over e7, where the arm picks the pawn,
  // and e5, where it puts it down; the raw frame has no such pixels.
  auto green = [](const cv::Vec3b& c) { return c[0] < 40 && c[1] > 220 && c[2] < 40; };
  const int path_green = count_near(path, {640, 360}, 720, green);
  CHECK(path_green > 200);
  CHECK(count_near(path, pixel("e7"), 25, green) > 10);
  CHECK(count_near(path, pixel("e5"), 25, green) > 10);
  CHECK(count_near(path, pixel("a2"), 25, green) == 0);
  // The square readings: 'w' in orange (BGR 0,200,255) and 'b' in magenta (255,0,200) at the
  // occupied squares' centres after the arm's e5, none at empty ones.
  auto orange = [](const cv::Vec3b& c) { return c[0] < 50 && c[1] > 170 && c[1] < 230 && c[2] > 220; };
  auto magenta = [](const cv::Vec3b& c) { return c[0] > 220 && c[1] < 50 && c[2] > 170 && c[2] < 230; };
  CHECK(count_near(cam2, pixel("e4"), 12, orange) > 5);
  CHECK(count_near(cam2, pixel("e5"), 12, magenta) > 5);
  CHECK(count_near(cam2, pixel("e7"), 12, magenta) == 0);
  CHECK(count_near(cam2, pixel("e2"), 12, orange) == 0);
  CHECK(count_near(cam2, pixel("a1"), 12, orange) > 5);
}
}  // TEST_SUITE("slow")
