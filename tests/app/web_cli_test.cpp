// The web view's command line and listening socket: `play --web` refuses a bad address or a
// port in use before the game starts (no game folder appears), `view` refuses a folder that is
// not a game, and the server's socket is bound to 127.0.0.1 unless another host is named (read
// from the kernel's socket table, /proc/net/tcp).
#include <doctest/doctest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../vision/pose_fixture.hpp"
#include "chessarm/test/files.hpp"
#include "cli/args.hpp"
#include "cli_capture.hpp"
#include "config/app_config.hpp"
#include "web/live_state.hpp"
#include "web/server.hpp"

namespace fs = std::filesystem;
using namespace chessarm::app;
using namespace chessarm::app::web;
using chessarm::test::run;

namespace {

using chessarm::vision::testing::shipped_sim_camera;

fs::path scratch(const std::string& name) { return chessarm::test::scratch_dir("webcli", name); }

/// The local address (hex, as /proc/net/tcp writes it, e.g. "0100007F") of the socket that
/// listens on `port`; "" when none does.
std::string listening_address(int port) {
  std::ifstream in("/proc/net/tcp");
  std::string line;
  std::getline(in, line);  // header
  char want[8];
  std::snprintf(want, sizeof want, ":%04X", static_cast<unsigned>(port));
  while (std::getline(in, line)) {
    std::istringstream s(line);
    std::string slot, local, remote, state;
    s >> slot >> local >> remote >> state;
    if (state == "0A" && local.size() > 5 && local.substr(local.size() - 5) == want) {
      return local.substr(0, local.size() - 5);
    }
  }
  return "";
}

}  // namespace

TEST_CASE("Web server: listens on 127.0.0.1 by default, on another address only when it is named") {
  const chessarm::planner::PlannerConfig cfg;
  LiveState live(cfg, shipped_sim_camera());
  auto local = WebServer::start(WebAddress{}, live);
  REQUIRE(local.has_value());
  CHECK(listening_address((*local)->port()) == "0100007F");  // 127.0.0.1
  WebAddress any;
  any.host = "0.0.0.0";
  auto everywhere = WebServer::start(any, live);
  REQUIRE(everywhere.has_value());
  CHECK(listening_address((*everywhere)->port()) == "00000000");
  // An address that is not this machine's (TEST-NET-1, RFC 5737) cannot be bound.
  WebAddress foreign;
  foreign.host = "192.0.2.1";
  auto refused = WebServer::start(foreign, live);
  REQUIRE_FALSE(refused.has_value());
  CHECK(refused.error().code == WebErrorCode::kBind);
  CHECK(refused.error().message.find("cannot listen on 192.0.2.1:0") != std::string::npos);
}

TEST_CASE("play --web: a bad address is a usage error before anything starts") {
  const fs::path d = scratch("bad");
  for (const char* bad : {"70000", "web", "localhost:", ":8080", "-1"}) {
    CAPTURE(bad);
    const std::string named = std::string("--web '") + bad + "'";
    CHECK_THROWS_WITH_AS(run(run_play, {"--game-dir", (d / "game").string(), "--web", bad}),
                         doctest::Contains(named.c_str()),
                         chessarm::cli::UsageError);
    CHECK_FALSE(fs::exists(d / "game"));
  }
  fs::remove_all(d);
}

TEST_CASE("play --web: a port in use is refused, naming the address, before the game starts") {
  const chessarm::planner::PlannerConfig cfg;
  LiveState live(cfg, shipped_sim_camera());
  auto taken = WebServer::start(WebAddress{}, live);
  REQUIRE(taken.has_value());
  const std::string port = std::to_string((*taken)->port());
  const fs::path d = scratch("busy");
  const auto r = run(run_play, {"--game-dir", (d / "game").string(), "--web", port});
  CHECK(r.rc == 2);
  CHECK(r.err.find("cannot listen on 127.0.0.1:" + port + " (port in use") != std::string::npos);
  CHECK_FALSE(fs::exists(d / "game"));  // no record, no arm, no engine was started
  fs::remove_all(d);
}

TEST_CASE("view: a folder that is not a recorded game is refused with the file named") {
  const fs::path d = scratch("view");
  const auto r = run(run_view, {(d / "nothing").string(), "--web", "0", "--seconds", "1"});
  CHECK(r.rc == 2);
  CHECK(r.err.find("game.json: cannot be read") != std::string::npos);
  CHECK_THROWS_WITH_AS(run(run_view, {d.string(), "--web", "99999"}),
                       doctest::Contains("PORT must be a number in 0..65535"),
                       chessarm::cli::UsageError);
  fs::remove_all(d);
}
