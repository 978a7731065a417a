// The web view's server and state (app/src/web/): addresses, read-only HTTP API, the event
// stream, a reader that never reads, the replay of a recorded game. Real HTTP over loopback
// with cpp-httplib's client; the page itself is tested in a browser (tests/integration).
#include <doctest/doctest.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <thread>

#include "../vision/pose_fixture.hpp"
#include "chessarm/arm/kinematics.hpp"
#include "chessarm/board/notation.hpp"
#include "config/app_config.hpp"
#include "game/record.hpp"
#include "soak/motion_log.hpp"
#include "web/live_state.hpp"
#include "web/replay.hpp"
#include "web/scene_json.hpp"
#include "web/server.hpp"
// After Eigen: cpp-httplib (with OpenSSL) breaks Eigen's product kernels when included first.
#include <httplib.h>

#include "chessarm/test/message_of.hpp"

using chessarm::test::message_of;

namespace fs = std::filesystem;
using namespace chessarm::app;
using namespace chessarm::app::web;
using chessarm::board::Position;

namespace {

using chessarm::vision::testing::shipped_sim_camera;

PlyRecorded ply(int n, const Position& before, const std::string& uci) {
  PlyRecorded r;
  const auto m = chessarm::board::parse_uci(before, uci);
  REQUIRE(m.has_value());
  r.after = before.play(*m);
  r.entry.ply = n;
  r.entry.uci = uci;
  r.entry.san = chessarm::board::to_san(before, *m);
  r.entry.fen_after = r.after.to_fen();
  r.entry.by = n % 2 ? "person" : "arm";
  return r;
}

// A two-motion plan: approach, grasp, lift.
chessarm::planner::MovePlan small_plan(const chessarm::planner::PlannerConfig& cfg) {
  chessarm::planner::MovePlan plan;
  Eigen::VectorXd q0 = Eigen::VectorXd::Zero(6), q1 = q0;
  q1[0] = 0.3;
  q1[1] = 0.2;
  chessarm::arm::JointTrajectory a;
  a.points = {{0.0, q0, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)},
              {1.0, q1, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)}};
  chessarm::arm::JointTrajectory b;
  b.points = {{0.0, q1, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)},
              {0.5, q0, Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)}};
  using K = chessarm::planner::PlanStep::Kind;
  plan.steps.push_back({K::kMotion, "approach", a, 0.0, false, 0.0, false, {}});
  plan.steps.push_back({K::kGripper, "grasp", {}, 0.012, true, 0.0, false, {}});
  plan.steps.push_back({K::kMotion, "lift", b, 0.0, false, 0.0, false, {}});
  plan.total_arm_time_s = 1.5;
  (void)cfg;
  return plan;
}

}  // namespace

TEST_CASE("Web address: PORT or HOST:PORT, 127.0.0.1 unless a host is named, bad text named") {
  const WebAddress a = parse_web_address("8080");
  CHECK(a.host == "127.0.0.1");
  CHECK(a.port == 8080);
  const WebAddress b = parse_web_address("0.0.0.0:9000");
  CHECK(b.host == "0.0.0.0");
  CHECK(b.port == 9000);
  CHECK(parse_web_address("0").port == 0);
  CHECK_THROWS_WITH_AS(parse_web_address("http"), "--web 'http': PORT must be a number in 0..65535",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_web_address("70000"), doctest::Contains("0..65535"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_web_address("localhost:"), doctest::Contains("PORT must be"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(parse_web_address(":80"), doctest::Contains("HOST before ':' is empty"),
                       std::invalid_argument);
}

TEST_CASE("Web server: serves the page and the state on 127.0.0.1, refuses every other method") {
  const chessarm::planner::PlannerConfig cfg;
  LiveState live(cfg, shipped_sim_camera());
  GameStarted g;
  g.start = g.position = Position::start();
  g.X_RB = cfg.X_RB.matrix();
  live.on_event(g);
  live.on_event(ply(1, Position::start(), "e2e4"));
  auto server = WebServer::start(WebAddress{}, live);
  REQUIRE_MESSAGE(server.has_value(), message_of(server));
  const int port = (*server)->port();
  CHECK(port > 0);
  CHECK((*server)->url() == "http://127.0.0.1:" + std::to_string(port) + "/");
  httplib::Client client("127.0.0.1", port);
  auto page = client.Get("/");
  REQUIRE(page);
  CHECK(page->status == 200);
  CHECK(page->body.find("<script src=\"three.min.js\">") != std::string::npos);
  auto three = client.Get("/three.min.js");
  REQUIRE(three);
  CHECK(three->body.find("REVISION") != std::string::npos);
  auto state = client.Get("/api/state");
  REQUIRE(state);
  const auto j = nlohmann::json::parse(state->body);
  CHECK(j.at("fen") == Position::start().play(*chessarm::board::parse_uci(Position::start(), "e2e4")).to_fen());
  CHECK(j.at("ply") == 1);
  CHECK(j.at("moves").at(0).at("san") == "e4");
  CHECK(j.at("arm").at("q_deg").size() == 6);
  CHECK(j.contains("last_frame"));
  auto scene = client.Get("/api/scene");
  REQUIRE(scene);
  const auto s = nlohmann::json::parse(scene->body);
  CHECK(s.at("bodies").size() == j.at("arm").at("bodies").size());
  CHECK(s.at("joints").size() == 6);
  CHECK(client.Get("/api/frame.jpg")->status == 404);  // no frame yet
  CHECK(client.Get("/api/replay")->status == 404);     // a live game
  auto refused = [](const httplib::Result& r) { return r && r->status == 405; };
  CHECK(refused(client.Post("/api/state")));
  CHECK(refused(client.Put("/api/state", "", "text/plain")));
  CHECK(refused(client.Patch("/api/arm", "{}", "application/json")));
  CHECK(refused(client.Delete("/api/arm")));
  CHECK(refused(client.Post("/move", "q=0", "text/plain")));
  CHECK(refused(client.Options("/api/events")));
  // GET of anything that is not a page or a reading does not exist.
  CHECK(client.Get("/api/move?uci=e2e4")->status == 404);
}

TEST_CASE("Web server: a port in use is refused with the address named") {
  const chessarm::planner::PlannerConfig cfg;
  LiveState live(cfg, shipped_sim_camera());
  auto first = WebServer::start(WebAddress{}, live);
  REQUIRE(first.has_value());
  WebAddress same;
  same.port = (*first)->port();
  auto second = WebServer::start(same, live);
  REQUIRE_FALSE(second.has_value());
  CHECK(second.error().code == WebErrorCode::kBind);
  CHECK(second.error().message ==
        "--web: cannot listen on 127.0.0.1:" + std::to_string(same.port) +
            " (port in use, or the host is not an address of this machine)");
}

TEST_CASE("Web server: the event stream starts with the state and then follows the game") {
  const chessarm::planner::PlannerConfig cfg;
  LiveState live(cfg, shipped_sim_camera());
  auto server = WebServer::start(WebAddress{}, live);
  REQUIRE(server.has_value());
  std::string received;
  std::atomic<bool> connected{false};
  std::thread reader([&] {
    httplib::Client client("127.0.0.1", (*server)->port());
    client.set_read_timeout(5, 0);
    (void)client.Get("/api/events", [&](const char* data, std::size_t n) {
      received.append(data, n);
      connected = true;
      return received.find("event: ply") == std::string::npos;  // stop after the first ply
    });
  });
  for (int i = 0; i < 250 && !connected; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  REQUIRE(connected);
  live.on_event(ply(1, Position::start(), "d2d4"));
  reader.join();
  CHECK(received.rfind("id: 0\nevent: state\ndata: {", 0) == 0);
  const auto at = received.find("event: ply\ndata: ");
  REQUIRE(at != std::string::npos);
  const auto line = received.substr(at + 17, received.find('\n', at + 17) - at - 17);
  CHECK(nlohmann::json::parse(line).at("san") == "d4");
}

TEST_CASE("Live state: a reader that fell behind the ring gets the whole state again") {
  const chessarm::planner::PlannerConfig cfg;
  LiveState live(cfg, shipped_sim_camera(), /*ring=*/8);
  for (int i = 0; i < 20; ++i) live.on_event(Note{"line " + std::to_string(i)});
  CHECK(live.last_seq() == 20);
  const auto behind = live.wait_messages(3, std::chrono::milliseconds(0));
  REQUIRE(behind.size() == 1);
  CHECK(behind[0].seq == 20);
  CHECK(behind[0].text.find("event: state") != std::string::npos);
  const auto recent = live.wait_messages(17, std::chrono::milliseconds(0));
  REQUIRE(recent.size() == 3);
  CHECK(recent[0].seq == 18);
  CHECK(recent[2].text.find("line 19") != std::string::npos);
  CHECK(live.wait_messages(20, std::chrono::milliseconds(10)).empty());
}

TEST_CASE("Web server: a reader that never reads does not hold up the game's events") {
  const chessarm::planner::PlannerConfig cfg;
  LiveState live(cfg, shipped_sim_camera(), 64);
  auto server = WebServer::start(WebAddress{}, live);
  REQUIRE(server.has_value());
  // A raw connection that asks for the stream and then never reads a byte.
  httplib::Client stuck("127.0.0.1", (*server)->port());
  std::thread t([&] {
    stuck.set_read_timeout(1, 0);
    (void)stuck.Get("/api/events", [](const char*, std::size_t) {
      std::this_thread::sleep_for(std::chrono::seconds(1));  // a reader far too slow
      return false;
    });
  });
  // 2,000 notes of 4 kB (8 MB, more than the socket buffers hold): every emit returns.
  const std::string big(4096, 'x');
  for (int i = 0; i < 2000; ++i) live.on_event(Note{big});
  CHECK(live.last_seq() == 2000);
  // Meanwhile another reader is served at once.
  httplib::Client other("127.0.0.1", (*server)->port());
  auto st = other.Get("/api/state");
  REQUIRE(st);
  CHECK(st->status == 200);
  t.join();
}

TEST_CASE("Scene JSON: a plan's tool path runs through FK of its samples, targets at the gripper steps") {
  const chessarm::planner::PlannerConfig cfg;
  const auto plan = small_plan(cfg);
  const auto j = tool_path_json(cfg, plan, 0.25);
  // 1.0 s at 0.25 s -> 5 points, 0.5 s -> 3 points.
  CHECK(j.at("path").size() == 8);
  REQUIRE(j.at("targets").size() == 1);
  Eigen::VectorXd q1 = Eigen::VectorXd::Zero(6);
  q1[0] = 0.3;
  q1[1] = 0.2;
  const Eigen::Vector3d p = chessarm::arm::fk_tool(cfg.model, q1).translation();
  CHECK(j["targets"][0][0].get<double>() == doctest::Approx(p.x()));
  CHECK(j["targets"][0][2].get<double>() == doctest::Approx(p.z()));
  CHECK(j.at("steps") == 3);
  const auto bodies = chessarm::planner::ar4_collision_bodies(cfg.model, cfg.gripper);
  const auto arm = arm_json(cfg, bodies, q1, 0.02);
  CHECK(arm.at("q_deg")[0].get<double>() == doctest::Approx(0.3 * 180 / M_PI));
  const auto poses = chessarm::planner::robot_body_poses(cfg.model, bodies, q1, 0.02);
  REQUIRE(arm.at("bodies").size() == poses.size());
  // Column-major: the translation is elements 12..14.
  CHECK(arm["bodies"].back()[12].get<double>() == doctest::Approx(poses.back().translation().x()));
}

TEST_CASE("Replay: the executed steps of a move interrupted twice") {
  const chessarm::planner::PlannerConfig cfg;
  chessarm::planner::MovePlan move;
  using K = chessarm::planner::PlanStep::Kind;
  for (const char* d : {"s0", "s1", "s2", "s3"}) {
    move.steps.push_back({K::kGripper, d, {}, 0.0, false, 0.0, false, {}});
  }
  // Fault in s1 (done 1): continuation "c1" + s1..s3 replanned; fault in s2 (done 2): s2, s3.
  chessarm::planner::MovePlan r1, r2;
  for (const char* d : {"c1", "r1s1", "r1s2", "r1s3"}) {
    r1.steps.push_back({K::kGripper, d, {}, 0.0, false, 0.0, false, {}});
  }
  for (const char* d : {"r2s2", "r2s3"}) {
    r2.steps.push_back({K::kGripper, d, {}, 0.0, false, 0.0, false, {}});
  }
  const auto steps = executed_steps(move, {{1, r1}, {2, r2}});
  std::string seq;
  for (const auto& s : steps) seq += s.description + " ";
  CHECK(seq == "s0 c1 r1s1 r2s2 r2s3 ");
  CHECK(executed_steps(move, {}).size() == 4);
}

TEST_CASE("Replay: a recorded game folder gives every ply's position, pieces and arm motion") {
  const fs::path dir = fs::temp_directory_path() / ("chessarm_web_replay_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const chessarm::planner::PlannerConfig cfg;
  GameSetup setup;
  setup.start_fen = Position::start().to_fen();
  setup.person_color = "white";
  auto record = GameRecord::create(dir, setup);
  REQUIRE(record.has_value());
  const PlyRecorded p1 = ply(1, Position::start(), "e2e4");
  const PlyRecorded p2 = ply(2, p1.after, "e7e5");
  REQUIRE(record->append(p1.entry, "").has_value());
  MotionLog log(dir);
  MotionRecord m;
  m.ply = 2;
  m.kind = "move";
  m.what = "arm plays e5";
  m.fen = p1.after.to_fen();
  m.move_uci = "e7e5";
  m.q_start = Eigen::VectorXd::Zero(6);
  m.plan = small_plan(cfg);
  std::string error;
  REQUIRE(log.write(m, &error) >= 0);
  REQUIRE(record->append(p2.entry, "").has_value());
  const ReplayData r = load_replay(dir, cfg, 0.25);
  REQUIRE(r.summary.at("plies").size() == 2);
  CHECK(r.summary["plies"][1].at("fen") == p2.after.to_fen());
  CHECK(r.summary["plies"][1].at("san") == "e5");
  CHECK(r.summary["plies"][1].at("pieces").size() == 32);
  CHECK(r.summary["plies"][1].at("motions").size() == 1);
  REQUIRE(r.plies.size() == 2);
  CHECK(r.plies[0].at("samples").empty());  // the person's ply
  // 5 + 3 samples of the two motions and one for the grasp between them.
  CHECK(r.plies[1].at("samples").size() == 9);
  CHECK(r.plies[1]["samples"].back().at("t").get<double>() == doctest::Approx(1.8));
  // A torn last line (a crash) is skipped, and the folder is left as it was.
  { std::ofstream(dir / "journal.jsonl", std::ios::app) << R"({"ply": 3, "uc)"; }
  const auto size = fs::file_size(dir / "journal.jsonl");
  CHECK(load_replay(dir, cfg).summary.at("plies").size() == 2);
  CHECK(fs::file_size(dir / "journal.jsonl") == size);
  CHECK_THROWS_WITH_AS(load_replay(dir / "nope", cfg), doctest::Contains("game.json: cannot be read"),
                       std::invalid_argument);
  fs::remove_all(dir);
}
