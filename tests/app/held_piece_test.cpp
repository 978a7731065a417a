// The record of a game that stopped with a piece in the gripper (play/held_piece.hpp): what
// --resume reads before anything moves.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "chessarm/test/files.hpp"
#include "play/held_piece.hpp"

namespace fs = std::filesystem;
using chessarm::app::HeldPiece;
using chessarm::app::read_held_piece;
using chessarm::app::write_held_piece;

TEST_CASE("Held piece: written and read back, none without the file, a malformed file named") {
  const fs::path dir = chessarm::test::scratch_path("held_piece", "game");
  fs::remove_all(dir);
  fs::create_directories(dir);
  CHECK_FALSE(read_held_piece(dir).has_value());
  REQUIRE(write_held_piece(dir, {"black queen on a1", "carry the black queen on a1 to b2", false})
              .empty());
  const auto h = read_held_piece(dir);
  REQUIRE(h.has_value());
  CHECK(h->piece == "black queen on a1");
  CHECK(h->step == "carry the black queen on a1 to b2");
  CHECK_FALSE(h->simulated);
  std::ofstream(dir / chessarm::app::kHeldPieceFile) << R"({"piece": "black queen on a1"})";
  CHECK_THROWS_WITH_AS(read_held_piece(dir),
                       ((dir / "held_piece.json").string() +
                        ": not a held-piece record (a JSON object with \"piece\", \"step\" "
                        "strings and \"simulated\" true/false)")
                           .c_str(),
                       std::runtime_error);
  std::ofstream(dir / chessarm::app::kHeldPieceFile) << "{";
  CHECK_THROWS_AS(read_held_piece(dir), std::runtime_error);
  // A folder that cannot take the file: the error says so, nothing is thrown.
  CHECK_FALSE(write_held_piece(dir / "missing", {"white king on e1", "lift", true}).empty());
}
