#include "play/held_piece.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "game/record.hpp"

namespace chessarm::app {

std::string write_held_piece(const std::filesystem::path& dir, const HeldPiece& h) {
  const nlohmann::json j = {{"piece", h.piece}, {"step", h.step}, {"simulated", h.simulated}};
  if (auto s = write_file_atomic(dir / kHeldPieceFile, j.dump(2) + "\n"); !s) {
    return s.error().message;
  }
  return "";
}

std::optional<HeldPiece> read_held_piece(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / kHeldPieceFile;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("piece") ||
      !j["piece"].is_string() || !j.contains("step") || !j["step"].is_string() ||
      !j.contains("simulated") || !j["simulated"].is_boolean()) {
    throw std::runtime_error(path.string() +
                             ": not a held-piece record (a JSON object with \"piece\", \"step\" "
                             "strings and \"simulated\" true/false)");
  }
  return HeldPiece{j["piece"].get<std::string>(), j["step"].get<std::string>(),
                   j["simulated"].get<bool>()};
}

}  // namespace chessarm::app
