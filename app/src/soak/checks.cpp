#include "soak/checks.hpp"

#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>

#include "chessarm/arm/trajectory.hpp"
#include "chessarm/board/notation.hpp"
#include "chessarm/board/pgn.hpp"
#include "game/record.hpp"
#include "play/arm_link.hpp"
#include "soak/motion_log.hpp"

namespace chessarm::app::soak {

std::string board_string(const board::Position& p) {
  std::string out;
  for (int s = 0; s < 64; ++s) {
    const auto pc = p.piece_on(board::Square(s));
    out += pc ? pc->to_char() : '.';
  }
  return out;
}

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}


void check_pgn(const fs::path& dir, const GameRecord& record, int max_plies, GameVerdict& v) {
  auto bad = [&](const std::string& m) { v.violations.push_back(m); };
  auto start = board::Position::from_fen(record.setup().start_fen);
  if (!start) return bad("game.json start_fen: " + start.error().message);
  // The journal alone: each move legal where it is played, each FEN the result of it.
  board::Game game(*start);
  for (const JournalEntry& e : record.entries()) {
    auto m = board::parse_uci(game.position(), e.uci);
    if (!m) return bad("journal ply " + std::to_string(e.ply) + " " + e.uci + ": " + m.error().message);
    if (!game.play(*m)) return bad("journal ply " + std::to_string(e.ply) + ": illegal " + e.uci);
    if (game.position().to_fen() != e.fen_after) {
      return bad("journal ply " + std::to_string(e.ply) + ": fen_after " + e.fen_after +
                 " is not the position after " + e.uci + " (" + game.position().to_fen() + ")");
    }
  }
  v.plies = static_cast<int>(record.entries().size());
  // The PGN: one game, parsed (SAN checked against the rules), identical moves.
  const auto games = board::read_pgn(slurp(dir / "game.pgn"));
  if (games.size() != 1) return bad("game.pgn holds " + std::to_string(games.size()) + " games");
  if (!games[0].game) return bad("game.pgn: " + games[0].game.error().message);
  const board::PgnGame& pg = *games[0].game;
  if (!(pg.start == *start)) bad("game.pgn starts from another position than game.json");
  const auto& nodes = pg.mainline.nodes;
  if (nodes.size() != record.entries().size()) {
    return bad("game.pgn has " + std::to_string(nodes.size()) + " plies, the journal " +
               std::to_string(record.entries().size()));
  }
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (board::to_uci(nodes[i].move) != record.entries()[i].uci) {
      return bad("ply " + std::to_string(i + 1) + ": game.pgn has " + board::to_uci(nodes[i].move) +
                 ", the journal " + record.entries()[i].uci);
    }
  }
  v.result = pg.result;
  std::string tag;
  for (const auto& [k, val] : pg.tags) {
    if (k == "Result") tag = val;
  }
  if (tag != pg.result) bad("game.pgn: Result tag '" + tag + "' but the movetext ends " + pg.result);
  if (record.result().empty()) {
    if (pg.result != "*") bad("game.pgn result " + pg.result + " but game.json has no result");
    if (v.plies != max_plies) {
      bad("the game stopped unfinished after " + std::to_string(v.plies) + " plies (cap " +
          std::to_string(max_plies) + ")");
    }
    if (game.outcome().result != board::GameResult::kOngoing && !game.outcome().claimable) {
      bad("the position is over by the rules but the game was not finished");
    }
    return;
  }
  if (pg.result != record.result()) {
    bad("game.pgn result " + pg.result + " but game.json says " + record.result());
  }
  const board::Outcome oc = game.outcome();
  const bool by_rules = oc.result != board::GameResult::kOngoing;
  if (by_rules && std::string(board::to_string(oc.result)) != record.result()) {
    bad("the rules give " + std::string(board::to_string(oc.result)) + " but the record says " +
        record.result());
  }
}

std::string injected_fault(const JournalEntry& e) {
  return e.diagnostics.is_object() ? e.diagnostics.value("fault", "") : "";
}

/// On the physical world: a mishap of the arm's own motion (a ply without an injected knock,
/// tip, loose or fling) -- a carried piece dropped or slipping more than 2 mm in the jaws, or
/// any piece the arm did not grasp displaced (sim_truth.carries / displaced).
void check_physics(const JournalEntry& e, const std::string& where, GameVerdict& v) {
  const std::string fault = injected_fault(e);
  if (fault == "knock" || fault == "tip" || fault == "loose" || fault == "fling") return;
  std::string what;
  for (const auto& c : e.sim_truth.value("carries", nlohmann::json::array())) {
    const std::string piece = c.value("piece", "?");
    if (c.value("dropped", false)) what += " " + piece + " dropped;";
    const double slip_mm = 1000.0 * c.value("slip_m", 0.0);
    if (slip_mm > 2.0) what += " " + piece + " slipped " + std::to_string(slip_mm) + " mm;";
  }
  for (const auto& d : e.sim_truth.value("displaced", nlohmann::json::array())) {
    what += " " + d.value("piece", "?") + " " + d.value("from", "?") + " -> " + d.value("to", "?") +
            " (" + std::to_string(1000.0 * d.value("distance_m", 0.0)) + " mm);";
  }
  if (!what.empty()) v.violations.push_back(where + ": physical mishap of the arm's own motion:" + what);
}

void check_truth(const GameRecord& record, GameVerdict& v) {
  auto start = board::Position::from_fen(record.setup().start_fen);
  if (!start) return;
  for (const JournalEntry& e : record.entries()) {
    const std::string where = "ply " + std::to_string(e.ply) + " (" + e.san + ")";
    if (!e.sim_truth.is_object()) {
      v.violations.push_back(where + ": the journal has no simulation ground truth");
      continue;
    }
    if (e.by == "person") {
      const std::string played = e.sim_truth.value("person_played", "");
      if (played != e.uci) {
        std::string violation = where;
        violation.append(": vision accepted ").append(e.uci);
        violation.append(" but the simulated person played ").append(played);
        v.violations.push_back(std::move(violation));
      }
    }
    check_physics(e, where, v);
    auto after = board::Position::from_fen(e.fen_after);
    const std::string truth = e.sim_truth.value("board", "");
    if (after && truth != board_string(*after)) {
      std::string diff;
      const std::string want = board_string(*after);
      for (int s = 0; s < 64 && s < static_cast<int>(truth.size()); ++s) {
        if (truth[static_cast<std::size_t>(s)] != want[static_cast<std::size_t>(s)]) {
          diff.append(" ").append(board::Square(s).to_string()).append(": real ");
          diff.append(1, truth[static_cast<std::size_t>(s)]).append(", recorded ");
          diff.append(1, want[static_cast<std::size_t>(s)]);
        }
      }
      std::string message = where;
      message.append(": the real board differs from the recorded position:").append(diff);
      v.violations.push_back(std::move(message));
    }
  }
}

bool same_steps(const planner::PlanStep& a, const planner::PlanStep& b) {
  if (a.kind != b.kind || a.description != b.description) return false;
  if (a.kind == planner::PlanStep::Kind::kGripper) {
    return a.gripper_width_m == b.gripper_width_m && a.grasp == b.grasp;
  }
  if (a.trajectory.points.size() != b.trajectory.points.size()) return false;
  for (std::size_t i = 0; i < a.trajectory.points.size(); ++i) {
    if (!a.trajectory.points[i].q.isApprox(b.trajectory.points[i].q, 1e-12) ||
        a.trajectory.points[i].t != b.trajectory.points[i].t) {
      return false;
    }
  }
  return true;
}

void check_motions(const fs::path& dir, const GameRecord& record,
                   const planner::PlannerConfig& base, GameVerdict& v) {
  std::vector<MotionRecord> motions;
  try {
    motions = read_motion_log(dir);
  } catch (const std::invalid_argument& e) {
    v.violations.push_back(std::string("motion log: ") + e.what());
    return;
  }
  std::map<int, const MotionRecord*> by_seq;
  for (const auto& m : motions) by_seq[m.seq] = &m;
  for (const MotionRecord& m : motions) {
    const std::string where = "motion " + std::to_string(m.seq) + " (ply " + std::to_string(m.ply) +
                              ", " + m.kind + ", " + m.what + ")";
    planner::PlannerConfig c = base;
    if (m.accel_scale != 1.0) {
      // Only the fault `fling` plans and streams a move at other limits, and only at 4x.
      bool fling = false;
      for (const JournalEntry& e : record.entries()) fling = fling || (e.ply == m.ply && injected_fault(e) == "fling");
      if (!fling || m.accel_scale != kFlingAccelScale) {
        char scale[32];
        std::snprintf(scale, sizeof scale, "%g", m.accel_scale);
        v.violations.push_back(where + ": streamed at " + scale +
                               "x the acceleration limits, not the fault fling's");
        continue;
      }
      c.model.set_limits(scaled_limits(c.model.limits(), m.accel_scale));
    }
    c.X_RB.matrix() = m.X_RB;
    c.tray_occupancy = m.tray;
    c.reserve_available = m.reserve;
    auto pos = board::Position::from_fen(m.fen);
    if (!pos) {
      v.violations.push_back(where + ": bad FEN: " + pos.error().message);
      continue;
    }
    if (m.kind == "resume") {
      auto it = by_seq.find(m.original);
      if (it != by_seq.end() &&
          (m.done < 0 || static_cast<std::size_t>(m.done) > it->second->plan.steps.size())) {
        v.violations.push_back(where + ": done = " + std::to_string(m.done) +
                               " steps of a plan of " +
                               std::to_string(it->second->plan.steps.size()));
        continue;
      }
    }
    const bool full = m.kind == "move" || (m.kind == "resume" && [&] {
                        auto it = by_seq.find(m.original);
                        if (it == by_seq.end()) return false;
                        for (int k = 0; k < m.done; ++k) {
                          // Only a grasp changes the world (an open with nothing held
                          // does not), so before the first grasp the world is `fen`'s.
                          const auto& st = it->second->plan.steps[static_cast<std::size_t>(k)];
                          if (st.kind == planner::PlanStep::Kind::kGripper && st.grasp) return false;
                        }
                        return true;
                      }());
    if (full) {
      auto mv = board::parse_uci(*pos, m.move_uci);
      if (!mv) {
        v.violations.push_back(where + ": move " + m.move_uci + ": " + mv.error().message);
        continue;
      }
      if (auto s = planner::verify(c, *pos, *mv, m.plan, m.q_start); !s) {
        v.violations.push_back(where + ": fails the re-check: " + s.error().message);
      }
      ++v.motions_verified;
      continue;
    }
    // Limits of every streamed trajectory, continuity from the recorded start.
    Eigen::VectorXd q = m.q_start;
    for (const planner::PlanStep& s : m.plan.steps) {
      if (s.kind != planner::PlanStep::Kind::kMotion) continue;
      if (s.trajectory.empty() || (s.trajectory.points.front().q - q).cwiseAbs().maxCoeff() > 1e-6) {
        v.violations.push_back(where + ": " + s.description + " does not start where the arm is");
        break;
      }
      if (auto st = arm::check_limits(s.trajectory, c.model.limits(), 1e-3, 1e-9, 16); !st) {
        v.violations.push_back(where + ": " + s.description + ": " + st.error().message);
      }
      q = s.trajectory.points.back().q;
    }
    if (m.kind == "resume") {
      auto it = by_seq.find(m.original);
      if (it == by_seq.end()) {
        v.violations.push_back(where + ": its original plan " + std::to_string(m.original) +
                               " is not in the log");
      } else {
        const auto& orig = it->second->plan.steps;
        const std::size_t rest = orig.size() - static_cast<std::size_t>(m.done);
        bool same = m.plan.steps.size() >= rest;
        for (std::size_t i = 0; same && i < rest; ++i) {
          same = same_steps(m.plan.steps[m.plan.steps.size() - rest + i], orig[m.done + i]);
        }
        if (!same) v.violations.push_back(where + ": its remaining steps differ from the checked plan");
      }
    }
    ++v.motions_limits_only;
  }
  // Every arm ply has the plan it streamed on disk.
  for (const JournalEntry& e : record.entries()) {
    if (e.by != "arm") continue;
    bool found = false;
    for (const auto& m : motions) found = found || (m.kind == "move" && m.ply == e.ply && m.move_uci == e.uci);
    if (!found) {
      v.violations.push_back("ply " + std::to_string(e.ply) + " (" + e.san +
                             "): the arm's move has no motion record");
    }
  }
}

}  // namespace

GameVerdict check_game(const fs::path& game_dir, const planner::PlannerConfig& base,
                       int max_plies) {
  GameVerdict v;
  auto record = GameRecord::open(game_dir);
  if (!record) {
    v.violations.push_back("record: " + record.error().message);
    return v;
  }
  const nlohmann::json setup = nlohmann::json::parse(slurp(game_dir / "game.json"), nullptr, false);
  if (setup.is_object()) v.reason = setup.value("reason", "");
  check_pgn(game_dir, *record, max_plies, v);
  check_truth(*record, v);
  check_motions(game_dir, *record, base, v);
  return v;
}

}  // namespace chessarm::app::soak
