// AppConfig::load: the shipped default file, strict keys and types, and an explicit tag layout.
#include <doctest/doctest.h>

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
