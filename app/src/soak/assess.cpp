#include "soak/assess.hpp"

#include <cstdio>

#include "chessarm/board/position.hpp"
#include "soak/checks.hpp"

namespace chessarm::app::soak {

bool serial_kind(const std::string& k) {
  return k == "garble" || k == "drop" || k == "disconnect" || k == "estop";
}

void assess(FaultOutcome& f, const std::vector<nlohmann::json>& j, bool game_ok, int board_tags) {
  const ScheduledFault& s = f.fault;
  auto entry = [&](int ply) -> const nlohmann::json* {
    return ply >= 1 && ply <= static_cast<int>(j.size()) ? &j[static_cast<std::size_t>(ply - 1)] : nullptr;
  };
  const nlohmann::json* e = entry(s.ply);
  if (s.kind == "kill") return;  // assessed by the runner
  if (!e) {
    f.evidence = "ply " + std::to_string(s.ply) + " not reached";
    return;
  }
  const nlohmann::json& d = (*e)["diagnostics"];
  const nlohmann::json& t = (*e)["timings"];
  f.injected = d.value("fault", "") == s.kind;
  if (!f.injected) {
    f.evidence = "not struck";
    return;
  }
  if (s.kind == "engine-crash" || s.kind == "engine-hang") {
    f.detected = d.value("engine_restarts", 0) >= 1;
    f.recovery_s = t.value("think_s", 0.0);
    f.evidence = "engine restarts " + std::to_string(d.value("engine_restarts", 0));
  } else if (serial_kind(s.kind)) {
    // The emulator strikes ~60 command lines into the move: this ply or the next arm ply.
    for (int p = s.ply; p <= s.ply + 2; p += 2) {
      const nlohmann::json* ep = entry(p);
      if (!ep || !(*ep)["diagnostics"].contains("recoveries")) continue;
      for (const auto& r : (*ep)["diagnostics"]["recoveries"]) {
        f.detected = true;
        f.recovery_s = std::max(f.recovery_s, r.value("recovery_s", 0.0));
        f.evidence = r.value("error", "") + " at ply " + std::to_string(p);
      }
      if (f.detected) break;
    }
    if (!f.detected) f.evidence = "no link error reported";
  } else if (s.kind == "knock" || s.kind == "tip") {
    // The post-move board check: "b4: expected b, seen ." (knock) or "piece lying on b4" (tip).
    f.detected = d.contains("board_fixes") && !d["board_fixes"].empty();
    f.recovery_s = t.value("vision_s", 0.0);
    f.evidence = f.detected ? d["board_fixes"][0].get<std::string>() : "no board fix asked";
  } else if (s.kind == "fling") {
    // One carry at 4x the acceleration limits: whatever it did (a slip, a drop, a piece
    // displaced) the post-move check must have seen, so the true board after the ply is the
    // recorded position (nothing done is the same board).
    const auto& truth = (*e).value("sim_truth", nlohmann::json::object());
    const auto after = board::Position::from_fen((*e).value("fen_after", ""));
    f.detected = after && truth.value("board", "") == board_string(*after);
    f.recovery_s = t.value("vision_s", 0.0);
    for (const auto& c : truth.value("carries", nlohmann::json::array())) {
      char line[96];
      std::snprintf(line, sizeof line, "%s slipped %.2f mm%s; ", c.value("piece", "?").c_str(),
                    1000.0 * c.value("slip_m", 0.0), c.value("dropped", false) ? ", dropped" : "");
      f.evidence += line;
    }
    const std::size_t fixes = d.contains("board_fixes") ? d["board_fixes"].size() : 0;
    f.evidence += std::to_string(fixes) + " board fix(es) asked";
  } else if (s.kind == "cover-tag") {
    const auto& v = d.value("vision", nlohmann::json::object());
    const int used = v.value("tags_used", board_tags);
    f.detected = used < board_tags || v.value("pose_reused", false);
    f.recovery_s = t.value("vision_s", 0.0);
    f.evidence = std::to_string(used) + " of " + std::to_string(board_tags) + " tags used";
  } else if (s.kind == "hand") {
    const auto& truth = (*e).value("sim_truth", nlohmann::json::object());
    const int hand = truth.value("hand_frames", 0);
    const long watched = d.value("vision", nlohmann::json::object()).value("frames_watched", 0L);
    f.detected = hand >= 8 && watched > hand;
    f.recovery_s = t.value("vision_s", 0.0);
    f.evidence = "hand in " + std::to_string(hand) + " frames, watched " + std::to_string(watched);
  }
  f.recovered = f.detected && game_ok;
}

}  // namespace chessarm::app::soak
