// The play loop's seeing steps (play/steps.hpp): stable views, the post-move check, the
// simulated world's scripted events.
#include <ostream>

#include "chessarm/vision/piece_types.hpp"
#include "chessarm/vision/squares.hpp"
#include "play/steps.hpp"

namespace chessarm::app {
namespace {

/// Asks the person whether the board is right although the camera disagrees. The simulated
/// person looks at the simulated world; a real one answers on stdin.
bool person_confirms_board(PlayContext& c, const board::Position& position,
                           const std::string& diff) {
  std::ostream& out = c.console.out;
  out << "board: I still read " << diff << ". Is the board right as it is? [y/N] " << std::flush;
  if (c.world && c.opponent) {
    const auto occ = c.world->occupancy();
    bool same = true;
    for (int s = 0; s < 64; ++s) {
      const auto want = position.piece_on(board::Square(s));
      const auto& got = occ[static_cast<std::size_t>(s)];
      same = same && want.has_value() == got.has_value() && (!want || *want == *got);
    }
    out << (same ? "y" : "n") << " (simulated person)\n";
    return same;
  }
  std::string line;
  return std::getline(c.console.in, line) && !line.empty() && (line[0] == 'y' || line[0] == 'Y');
}

/// Before the first move, on the simulated camera with tags: the order of the pieces on both
/// home ranks ("" when it is the expected one; vision/piece_types.hpp). A real set's pieces are
/// not the renderer's solids, so a real camera checks the colours only (docs/play.md).
std::string home_rank_diff(const PlayContext& c, const board::Position& position,
                           const Sighting& view) {
  if (!c.game.moves().empty() || !c.sim_camera() || c.eyes->tagless()) return {};
  const auto check = vision::check_home_ranks(view.image, c.camera_model, view.pose.X_CB,
                                              c.pcfg.board, position);
  return check.ok() ? std::string() : "pieces in another order: " + check.differences();
}

/// The view shows `position`: it becomes the reference the next move is read against.
void accept_view(PlayContext& c, const board::Position& position, const Sighting& view) {
  c.eyes->learn(view, position);
  c.reference = view.squares;
  c.last_view = view;
}

}  // namespace

std::string occupancy_diff(const vision::SquareObservations& want,
                           const vision::SquareObservations& seen) {
  std::string out;
  for (int s = 0; s < 64; ++s) {
    const board::Square sq(s);
    if (want[sq].state != seen[sq].state) {
      if (!out.empty()) out += ", ";
      out += sq.to_string() + " expected " + vision::to_char(want[sq].state) + " seen " +
             vision::to_char(seen[sq].state);
    } else if (!(seen[sq].visible_fraction > 0)) {
      if (!out.empty()) out += ", ";
      out += sq.to_string() + " unreadable (expected " + vision::to_char(want[sq].state) + ")";
    }
  }
  return out;
}

void world_tick(PlayContext& c) {
  if (!c.script.empty()) {
    auto f = std::move(c.script.front());
    c.script.pop_front();
    f();
  }
}

void emit_frame(const PlayContext& c, const Sighting& view, const std::string& purpose) {
  FrameRead f;
  f.ply = static_cast<int>(c.game.moves().size());
  f.purpose = purpose;
  f.image = view.image;
  f.squares = view.squares;
  f.X_CB = view.pose.X_CB.matrix();
  f.tags_used = view.pose.tags_used;
  f.rms_error_px = view.pose.rms_error_px;
  f.pose_reused = view.pose_reused;
  f.frames = c.eyes->frames();
  if (c.world) f.world_pieces = c.world->scene().pieces;
  c.bus.emit(f);
}

Sighting look_stable(PlayContext& c, int frames, const std::string& what) {
  clear_view(c, what);
  auto s = c.eyes->wait_stable(frames, [&](int) { world_tick(c); });
  if (!s) throw PlayAbort{kPlayFailed, what + ": " + s.error().message};
  emit_frame(c, *s, what);
  return std::move(*s);
}

void await_position(PlayContext& c, const board::Position& position, Sighting view,
                    const std::string& what) {
  const auto want = vision::SquareObservations::from_position(position);
  for (int attempt = 0;; ++attempt) {
    std::string diff;
    if (view.squares.to_string() == want.to_string()) {
      // The right squares are occupied; a piece tipped over in place still occupies its square
      // (the lying-piece test needs the tags' pose and the simulated set).
      if (!c.eyes->reads_set()) {
        for (const auto& l : vision::find_lying_pieces(view.image, c.camera_model, view.pose.X_CB,
                                                       c.pcfg.board, vision::square_pieces(position))) {
          diff += (diff.empty() ? "piece lying on " : ", ") + l.square.to_string();
        }
      }
      if (diff.empty()) diff = home_rank_diff(c, position, view);
      if (diff.empty()) {
        accept_view(c, position, view);
        return;
      }
    } else {
      diff = occupancy_diff(want, view.squares);
    }
    c.bus.emit(BoardMismatch{static_cast<int>(c.game.moves().size()), what, diff});
    c.diagnostics["board_fixes"].push_back(diff);
    if (attempt >= 2 && person_confirms_board(c, position, diff)) {
      // The person, who sees the real board, says it is right: the camera misreads a square
      // (recorded in the journal). Learn the board's look from this frame and go on; the
      // camera's own reading stays the reference: inference scores changes, so a square
      // misread the same way before and after the person's move costs nothing.
      c.diagnostics["board_confirmed_by_person"].push_back(diff);
      accept_view(c, position, view);
      return;
    }
    if (attempt >= 3) throw PlayAbort{kPlayFailed, "the board still does not show the " + what};
    if (c.world) {
      sim::World* w = c.world.get();
      const board::Position fixed = position;
      c.script.emplace_back([w] { w->set_occluder(w->hand_over(board::Square(27))); });
      c.script.emplace_back([w, fixed] { w->fix_board(fixed); });
      c.script.emplace_back([w] { w->set_occluder(std::nullopt); });
    }
    view = look_stable(c, c.sim_camera() ? 40 : 100000, "waiting for the board to be fixed");
  }
}

}  // namespace chessarm::app
