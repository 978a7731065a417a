#include "soak/assess.hpp"

#include <cstdio>

#include "chessarm/board/position.hpp"
#include "soak/checks.hpp"

namespace chessarm::app::soak {

namespace {

/// fling (one carry at 4x the acceleration limits) and loose (the grip at half its force):
/// whatever the fault did -- a slip, a drop, a piece displaced -- the post-move check must have
/// seen, so the true board after the ply (sim_truth.board) is the recorded position. A carry
/// that held with nothing displaced leaves the same board: detected, nothing to find.
void assess_physical(FaultOutcome& f, const nlohmann::json& e, const nlohmann::json& d,
                     const nlohmann::json& t) {
  nlohmann::json truth = e.value("sim_truth", nlohmann::json::object());
  if (!truth.is_object()) truth = nlohmann::json::object();
  const auto after = board::Position::from_fen(e.value("fen_after", ""));
  const std::string real = truth.value("board", "");
  f.detected = after && real == board_string(*after);
  f.recovery_s = t.value("vision_s", 0.0);
  bool mishap = false;
  for (const auto& c : truth.value("carries", nlohmann::json::array())) {
    const double slip_mm = 1000.0 * c.value("slip_m", 0.0);
    const bool dropped = c.value("dropped", false);
    mishap = mishap || dropped || slip_mm > 2.0;
    char line[96];
    std::snprintf(line, sizeof line, "%s slipped %.2f mm%s; ", c.value("piece", "?").c_str(),
                  slip_mm, dropped ? ", dropped" : "");
    f.evidence += line;
  }
  const std::size_t displaced = truth.value("displaced", nlohmann::json::array()).size();
  const std::size_t fixes = d.contains("board_fixes") ? d["board_fixes"].size() : 0;
  if (displaced > 0) f.evidence += std::to_string(displaced) + " piece(s) displaced; ";
  f.evidence += std::to_string(fixes) + " board fix(es) asked";
  if (!f.detected) {
    f.evidence += after ? "; the real board differs from the recorded position on"
                        : "; no fen_after";
    if (after && real.size() == 64) {
      const std::string want = board_string(*after);
      for (int sq = 0; sq < 64; ++sq) {
        if (real[static_cast<std::size_t>(sq)] != want[static_cast<std::size_t>(sq)]) {
          f.evidence.append(" ").append(board::Square(sq).to_string());
        }
      }
    }
  } else if (!mishap && displaced == 0 && fixes == 0) {
    f.evidence += "; the grip held, nothing to find";
  }
}

}  // namespace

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
  } else if (s.kind == "fling" || s.kind == "loose") {
    assess_physical(f, *e, d, t);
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
