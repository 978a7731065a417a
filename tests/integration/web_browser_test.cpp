// The web view in a real browser: Debian's Chromium, headless (as root: --no-sandbox), with
// SwiftShader's software WebGL, loads the page served by the real `chessarm` binary. Each
// Chromium start costs ~10 s on the shared host, so both cases are in the slow suite.
// - `chessarm view` of a small recorded game: a screenshot whose 3-D canvas is not blank, the
//   page's FEN, drawn board and arm joints at a chosen ply equal the record's
//   (--virtual-time-budget: the page's fetches and animation frames run before the dump);
// - `chessarm play --web`: one browser follows a short simulated game; after the game the
//   page's own record says, for every ply it received, the FEN and the board it drew, which
//   joint states it drew, and what its 3-D canvas showed; each must equal the journal, lie on
//   the streamed trajectories (motion log), and not be blank.
#include <doctest/doctest.h>
#include <sys/stat.h>

#include <chrono>
#include <csignal>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <regex>
#include <set>
#include <thread>

#include "chessarm/board/notation.hpp"
#include "chessarm/board/position.hpp"
#include "cli_run.hpp"
#include "game/record.hpp"
#include "soak/motion_log.hpp"

namespace fs = std::filesystem;
using chessarm::board::Position;

namespace {

constexpr const char* kChromium = "/usr/bin/chromium";

// Each program in a process group of its own (Chromium starts helpers).
pid_t spawn(const std::string& exe, const std::vector<std::string>& args, const fs::path& out) {
  return chessarm::test::spawn(exe, args, out, {}, true);
}

using chessarm::test::wait_exit;

// The server's URL from the "web: URL" / "view: URL" line, waiting up to `seconds`.
std::string wait_for_url(const fs::path& out, double seconds) {
  const std::regex url(R"((?:web|view): (http://127\.0\.0\.1:\d+/))");
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds) {
    std::smatch m;
    const std::string text = cli_run::slurp(out);
    if (std::regex_search(text, m, url)) return m[1];
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return "";
}

std::vector<std::string> chromium_args(const fs::path& profile, int timeout_ms) {
  return {"--headless", "--no-sandbox", "--no-first-run", "--disable-gpu",
          "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
          "--user-data-dir=" + profile.string(), "--window-size=1200,800",
          "--timeout=" + std::to_string(timeout_ms)};
}

// data-NAME="..." of the status element in a dumped DOM (HTML entities of JSON decoded).
std::string data_attr(const std::string& dom, const std::string& name) {
  const std::string key = "data-" + name + "=\"";
  const auto at = dom.find(key);
  if (at == std::string::npos) return "";
  const auto end = dom.find('"', at + key.size());
  std::string v = dom.substr(at + key.size(), end - at - key.size());
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"&quot;", "\""}, {"&lt;", "<"}, {"&gt;", ">"}, {"&amp;", "&"}}) {
    for (std::size_t p; (p = v.find(from)) != std::string::npos;) v.replace(p, from.size(), to);
  }
  return v;
}

using cli_run::occupancy_of;

// A recorded two-ply game with one arm motion, written with the record and motion-log code.
fs::path small_game(const fs::path& dir) {
  using namespace chessarm::app;
  GameSetup setup;
  setup.start_fen = Position::start().to_fen();
  setup.person_color = "white";
  auto record = GameRecord::create(dir, setup);
  REQUIRE(record.has_value());
  Position p = Position::start();
  for (const auto* uci : {"e2e4", "e7e5"}) {
    const auto m = chessarm::board::parse_uci(p, uci);
    REQUIRE(m.has_value());
    JournalEntry e;
    e.ply = static_cast<int>(record->entries().size()) + 1;
    e.uci = uci;
    e.san = chessarm::board::to_san(p, *m);
    p = p.play(*m);
    e.fen_after = p.to_fen();
    e.by = e.ply % 2 ? "person" : "arm";
    if (e.by == "arm") {
      MotionLog log(dir);
      MotionRecord r;
      r.ply = e.ply;
      r.kind = "move";
      r.what = "arm plays e5";
      r.q_start = Eigen::VectorXd::Zero(6);
      chessarm::arm::JointTrajectory t;
      Eigen::VectorXd q1 = Eigen::VectorXd::Zero(6);
      q1 << 0.4, 0.3, -0.2, 0.0, 0.5, 0.0;
      t.points = {{0.0, r.q_start, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)},
                  {2.0, q1, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)}};
      r.plan.steps.push_back({chessarm::planner::PlanStep::Kind::kMotion, "approach", t, 0.0,
                              false, 0.0, false, {}});
      r.plan.total_arm_time_s = 2.0;
      std::string error;
      REQUIRE(log.write(r, &error) >= 0);
    }
    REQUIRE(record->append(e, "").has_value());
  }
  return dir;
}

std::string decode_base64(const std::string& in) {
  static const std::string kAlphabet =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  int bits = 0;
  unsigned value = 0;
  for (const char c : in) {
    const auto at = kAlphabet.find(c);
    if (at == std::string::npos) continue;  // '=' padding
    value = (value << 6) | static_cast<unsigned>(at);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((value >> bits) & 0xff));
    }
  }
  return out;
}

// Every joint state [rad] the logged motions pass through, every 20 ms of trajectory time.
std::vector<Eigen::VectorXd> logged_states(const fs::path& game) {
  std::vector<Eigen::VectorXd> out;
  for (const auto& m : chessarm::app::read_motion_log(game)) {
    for (const auto& step : m.plan.steps) {
      const auto& tr = step.trajectory;
      if (tr.empty()) continue;
      for (double t = 0;; t += 0.02) {
        out.push_back(tr.at(std::min(t, tr.duration())).q);
        if (t >= tr.duration()) break;
      }
    }
  }
  return out;
}

// How much of an image is not one flat colour: the fraction of pixels away from the median.
double drawn_fraction(const cv::Mat& bgr) {
  cv::Mat gray;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  std::vector<uchar> v(gray.begin<uchar>(), gray.end<uchar>());
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  const int median = v[v.size() / 2];
  int off = 0;
  for (int y = 0; y < gray.rows; ++y) {
    for (int x = 0; x < gray.cols; ++x) off += std::abs(gray.at<uchar>(y, x) - median) > 12 ? 1 : 0;
  }
  return static_cast<double>(off) / (gray.rows * gray.cols);
}

}  // namespace

TEST_SUITE("slow") {
TEST_CASE("Web view: Chromium draws the 3-D scene of a recorded game and shows its position and arm at a chosen ply") {
  REQUIRE_MESSAGE(fs::exists(kChromium), "chromium is not installed (scripts/setup installs it)");
  const fs::path d = cli_run::scratch("web_view");
  const fs::path game = small_game(d / "game");
  const pid_t view = spawn(CHESSARM_EXE, {"view", game.string(), "--web", "0", "--seconds", "240"},
                           d / "view.out");
  const std::string url = wait_for_url(d / "view.out", 60);
  INFO(cli_run::slurp(d / "view.out"));
  REQUIRE(!url.empty());

  // The page at ply 2 (after 1. e4 e5): its FEN, the board it draws, the arm at the end of
  // the recorded motion of that ply.
  const pid_t dump = spawn(kChromium, [&] {
    auto a = chromium_args(d / "profile1", 60000);
    a.insert(a.end(), {"--virtual-time-budget=10000", "--dump-dom", url + "?ply=2"});
    return a;
  }(), d / "dom1.html");
  CHECK(wait_exit(dump) == 0);
  const std::string dom = cli_run::slurp(d / "dom1.html");
  const auto journal = cli_run::journal(game);
  REQUIRE(journal.size() == 2);
  CHECK(data_attr(dom, "webgl") == "ok");
  CHECK(data_attr(dom, "ply") == "2");
  CHECK(data_attr(dom, "fen") == journal[1].at("fen_after").get<std::string>());
  CHECK(data_attr(dom, "board") == occupancy_of(journal[1].at("fen_after")));
  CHECK(std::atoi(data_attr(dom, "frames-drawn").c_str()) > 0);
  const std::string q_text = data_attr(dom, "q-deg");
  INFO("page joints: " << q_text);
  const auto q = nlohmann::json::parse(q_text.empty() ? "[]" : q_text);
  const std::vector<double> q1 = {0.4, 0.3, -0.2, 0.0, 0.5, 0.0};  // small_game's arm motion end
  REQUIRE(q.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) CHECK(q[i].get<double>() == doctest::Approx(q1[i] * 180 / M_PI).epsilon(1e-4));

  // A screenshot: the 3-D canvas (left 3/5 below the header) is drawn.
  const pid_t shot = spawn(kChromium, [&] {
    auto a = chromium_args(d / "profile2", 60000);
    a.insert(a.end(), {"--virtual-time-budget=10000", "--screenshot=" + (d / "shot.png").string(), url});
    return a;
  }(), d / "shot.out");
  CHECK(wait_exit(shot) == 0);
  const cv::Mat png = cv::imread((d / "shot.png").string());
  REQUIRE(!png.empty());
  const cv::Mat canvas = png(cv::Rect(10, 60, png.cols * 3 / 5 - 20, png.rows - 80));
  const double drawn = drawn_fraction(canvas);
  INFO("drawn fraction of the 3-D canvas: " << drawn);
  CHECK(drawn > 0.05);  // the board, pieces and arm cover well over 5 % of the view
  ::kill(view, SIGTERM);
  CHECK(wait_exit(view) == 0);
}

TEST_CASE("Web view: a browser follows a live game: the board after every ply, the arm's joints from the stream") {
  REQUIRE_MESSAGE(fs::exists(kChromium), "chromium is not installed (scripts/setup installs it)");
  const fs::path d = cli_run::game_scratch(CHESSARM_EXE, "web_live");
  const pid_t game = spawn(CHESSARM_EXE,
                           {"play", "--game-dir", (d / "game").string(), "--nodes", "20000",
                            "--speed", "3", "--quiet", "--max-plies", "4", "--web", "0"},
                           d / "play.out");
  const std::string url = wait_for_url(d / "play.out", 60);
  INFO(cli_run::slurp(d / "play.out"));
  REQUIRE(!url.empty());
  // One browser for the whole game: ?hold keeps the page loading until the server ends with
  // the game, then --dump-dom writes what the page recorded (the timeout is only a bound).
  auto args = chromium_args(d / "profile", 600000);
  args.insert(args.end(), {"--dump-dom", url + "?hold=1"});
  const pid_t browser = spawn(kChromium, args, d / "dom.html");
  CHECK(wait_exit(game) == 5);  // the ply limit
  CHECK(wait_exit(browser) == 0);
  const std::string dom = cli_run::slurp(d / "dom.html");
  const auto journal = cli_run::journal(d / "game");
  REQUIRE(journal.size() == 4);
  CHECK(data_attr(dom, "webgl") == "ok");
  const auto plies = nlohmann::json::parse(data_attr(dom, "plies").empty() ? "[]" : data_attr(dom, "plies"));
  INFO("page saw: " << plies.dump());
  // Every ply reached the page, and for each the page showed the game's FEN and drew the
  // pieces where that position has them (in simulation: where the world has them).
  REQUIRE(plies.size() == journal.size());
  for (std::size_t i = 0; i < plies.size(); ++i) {
    const auto& j = journal[i];
    CHECK(plies[i].at("ply") == j.at("ply"));
    CHECK(plies[i].at("fen") == j.at("fen_after"));
    CHECK(plies[i].at("board") == j.at("sim_truth").at("board"));
    CHECK(plies[i].at("board") == occupancy_of(j.at("fen_after")));
  }
  // The arm's joints in the page followed the stream: many distinct states, each on one of
  // the streamed trajectories within the driver's 3 deg tracking tolerance (the measured
  // joints lag the set-points), and the last one where the last motion ended.
  const auto seen = nlohmann::json::parse(data_attr(dom, "arm-seen").empty() ? "[]" : data_attr(dom, "arm-seen"));
  std::set<std::string> distinct;
  for (const auto& q : seen) distinct.insert(q.dump());
  INFO("distinct joint states drawn: " << distinct.size());
  CHECK(distinct.size() >= 20);
  const std::vector<Eigen::VectorXd> logged = logged_states(d / "game");
  REQUIRE(!logged.empty());
  double worst = 0;
  for (const auto& q : seen) {
    REQUIRE(q.size() == 6);
    double best = 1e9;
    for (const Eigen::VectorXd& l : logged) {
      double d_max = 0;
      for (int i = 0; i < 6; ++i) {
        d_max = std::max(d_max, std::abs(q[static_cast<std::size_t>(i)].get<double>() - l[i] * 180 / M_PI));
      }
      best = std::min(best, d_max);
    }
    worst = std::max(worst, best);
  }
  INFO("largest distance of a drawn joint state from the logged trajectories: " << worst << " deg");
  CHECK(worst <= 3.0);
  const auto motions = chessarm::app::read_motion_log(d / "game");
  REQUIRE(!motions.empty());
  REQUIRE(!seen.empty());
  const auto& steps = motions.back().plan.steps;
  const auto last_motion = std::find_if(steps.rbegin(), steps.rend(), [](const auto& s) {
    return s.kind == chessarm::planner::PlanStep::Kind::kMotion && !s.trajectory.empty();
  });
  REQUIRE(last_motion != steps.rend());
  const Eigen::VectorXd q_end = last_motion->trajectory.points.back().q;
  for (int i = 0; i < 6; ++i) {
    // The page keeps 0.01 deg.
    CHECK(std::abs(seen.back()[static_cast<std::size_t>(i)].get<double>() - q_end[i] * 180 / M_PI) <= 0.006);
  }
  // The 3-D canvas as the page drew it at the end of the game is not blank.
  const std::string canvas_url = data_attr(dom, "canvas");
  const std::string kPrefix = "data:image/png;base64,";
  REQUIRE(canvas_url.rfind(kPrefix, 0) == 0);
  const std::string png = decode_base64(canvas_url.substr(kPrefix.size()));
  const cv::Mat canvas = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
  REQUIRE(!canvas.empty());
  const double drawn = drawn_fraction(canvas);
  INFO("drawn fraction of the live 3-D canvas: " << drawn);
  CHECK(drawn > 0.05);
}
}  // TEST_SUITE("slow")
