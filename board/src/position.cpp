// Position: FEN parse/emit with validation, public move API on top of the internal generator.
#include "chessarm/board/position.hpp"

#include <charconv>
#include <string>
#include <vector>

#include "chessarm/board/notation.hpp"
#include "movegen.hpp"

namespace chessarm::board {

using detail::bit;
using detail::Bitboard;
using detail::g_tables;
using A = detail::PositionAccess;

namespace {

constexpr std::string_view kStartFen = "rnbqkbnr/pppppppp/8/8/8/8/PPPPPPPP/RNBQKBNR w KQkq - 0 1";

std::vector<std::string_view> split_ws(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r')) ++i;
    const size_t j = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\n' && s[i] != '\r') ++i;
    if (i > j) out.push_back(s.substr(j, i - j));
  }
  return out;
}

std::optional<long> parse_counter(std::string_view s) {
  if (s.empty() || s.size() > 9) return std::nullopt;
  long v = 0;
  for (char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + (c - '0');
  }
  return v;
}

Unexpected<FenError> fen_fail(FenErrorCode code, const std::string& field,
                              const std::string& what) {
  return fail(code, "FEN field " + field + ": " + what);
}

std::string quoted(std::string_view s) { return "'" + std::string(s) + "'"; }

}  // namespace

Position::Position(EmptyTag) {
  detail::init_tables();
  board_.fill(kNoPiece);
}

Position::Position() { *this = start(); }

Position Position::start() {
  static const Position kStart = from_fen(kStartFen).value();
  return kStart;
}

Expected<Position, FenError> Position::from_fen(std::string_view fen) {
  const auto fields = split_ws(fen);
  if (fields.size() != 6 && fields.size() != 4) {
    return fail(FenErrorCode::kFieldCount,
                "FEN has " + std::to_string(fields.size()) +
                    " fields (must be 6: placement, side to move, castling, en passant, "
                    "halfmove clock, fullmove number)");
  }
  Position p{EmptyTag{}};

  // Field 1: piece placement, rank 8 first.
  {
    const std::string field = "1 (piece placement)";
    const std::string_view placement = fields[0];
    int rank = 7;
    int file = 0;
    bool last_digit = false;
    int ranks_seen = 1;
    for (const char& c : placement) {
      if (c == '/') {
        if (file != 8)
          return fen_fail(FenErrorCode::kPlacement, field,
                          "rank " + std::to_string(rank + 1) + " has " + std::to_string(file) +
                              " squares (must be 8)");
        ++ranks_seen;
        if (ranks_seen > 8)
          return fen_fail(FenErrorCode::kPlacement, field, "more than 8 ranks (must be 8)");
        --rank;
        file = 0;
        last_digit = false;
        continue;
      }
      if (c >= '1' && c <= '8') {
        if (last_digit)
          return fen_fail(FenErrorCode::kPlacement, field,
                          "adjacent digits in rank " + std::to_string(rank + 1) +
                              " (write the sum as one digit)");
        file += c - '0';
        last_digit = true;
        if (file > 8)
          return fen_fail(FenErrorCode::kPlacement, field,
                          "rank " + std::to_string(rank + 1) + " has more than 8 squares");
        continue;
      }
      const auto piece = Piece::from_char(c);
      if (!piece) {
        return fen_fail(FenErrorCode::kPlacement, field,
                        "bad character " + quoted(std::string_view(&c, 1)) +
                            " in rank " + std::to_string(rank + 1) +
                            " (pieces are PNBRQK/pnbrqk, empty squares digits 1-8)");
      }
      if (file >= 8)
        return fen_fail(FenErrorCode::kPlacement, field,
                        "rank " + std::to_string(rank + 1) + " has more than 8 squares");
      A::put(p, A::code(piece->color, piece->type), rank * 8 + file);
      ++file;
      last_digit = false;
    }
    if (file != 8)
      return fen_fail(FenErrorCode::kPlacement, field,
                      "rank " + std::to_string(rank + 1) + " has " + std::to_string(file) +
                          " squares (must be 8)");
    if (ranks_seen != 8)
      return fen_fail(FenErrorCode::kPlacement, field,
                      "has " + std::to_string(ranks_seen) + " ranks (must be 8)");

    for (Color c : {Color::kWhite, Color::kBlack}) {
      const std::string name(to_string(c));
      const int kings = detail::popcount(p.pieces(c, PieceType::kKing));
      if (kings != 1)
        return fen_fail(FenErrorCode::kKings, field,
                        kings == 0
                            ? "no " + name + " king (must be exactly one)"
                            : std::to_string(kings) + " " + name + " kings (must be exactly one)");
      const Bitboard pawns = p.pieces(c, PieceType::kPawn);
      if ((pawns & (detail::kRank1 | detail::kRank8)) != 0) {
        return fen_fail(
            FenErrorCode::kPawns, field,
            name + " pawn on " +
                Square(detail::lsb(pawns & (detail::kRank1 | detail::kRank8))).to_string() +
                " (pawns cannot stand on rank 1 or 8)");
      }
      const int total = detail::popcount(A::by_color(p, c));
      if (total > 16)
        return fen_fail(FenErrorCode::kPlacement, field,
                        std::to_string(total) + " " + name + " pieces (at most 16)");
      const int npawns = detail::popcount(pawns);
      if (npawns > 8)
        return fen_fail(FenErrorCode::kPawns, field,
                        std::to_string(npawns) + " " + name + " pawns (at most 8)");
      // Pieces beyond the initial set must be promoted pawns.
      const int initial[5] = {8, 2, 2, 2, 1};
      int promoted = 0;
      for (int t = 1; t <= 4; ++t) {
        const int n = detail::popcount(p.pieces(c, static_cast<PieceType>(t)));
        if (n > initial[t]) promoted += n - initial[t];
      }
      if (promoted > 8 - npawns)
        return fen_fail(FenErrorCode::kPlacement, field,
                        name + " has " + std::to_string(promoted) +
                            " pieces beyond the initial set but only " +
                            std::to_string(8 - npawns) + " pawns can have promoted");
    }
    const int wk = A::king_square(p, Color::kWhite);
    const int bk = A::king_square(p, Color::kBlack);
    if ((g_tables.king[wk] & bit(bk)) != 0)
      return fen_fail(FenErrorCode::kKings, field,
                      "the kings on " + Square(wk).to_string() + " and " + Square(bk).to_string() +
                          " are adjacent");
  }

  // Field 2: side to move.
  if (fields[1] == "w") {
    p.side_ = Color::kWhite;
  } else if (fields[1] == "b") {
    p.side_ = Color::kBlack;
  } else {
    return fen_fail(FenErrorCode::kSideToMove, "2 (side to move)",
                    quoted(fields[1]) + " (must be 'w' or 'b')");
  }

  // Field 3: castling rights, "-" or a subset of "KQkq" in that order.
  {
    const std::string field = "3 (castling)";
    const std::string_view c = fields[2];
    if (c != "-") {
      constexpr std::string_view kOrder = "KQkq";
      size_t next = 0;
      for (char ch : c) {
        const size_t i = kOrder.find(ch);
        if (i == std::string_view::npos)
          return fen_fail(FenErrorCode::kCastling, field,
                          "bad character " + quoted(std::string_view(&ch, 1)) + " in " + quoted(c) +
                              " (must be '-' or letters of KQkq)");
        if (i < next)
          return fen_fail(
              FenErrorCode::kCastling, field,
              quoted(c) + " repeats or misorders rights (write them in the order KQkq)");
        next = i + 1;
        p.castling_ |= static_cast<uint8_t>(1 << i);
      }
    }
    struct Need {
      uint8_t right;
      char letter;
      Color color;
      int king;
      int rook;
    };
    constexpr Need kNeeds[] = {{kWhiteKingside, 'K', Color::kWhite, 4, 7},
                               {kWhiteQueenside, 'Q', Color::kWhite, 4, 0},
                               {kBlackKingside, 'k', Color::kBlack, 60, 63},
                               {kBlackQueenside, 'q', Color::kBlack, 60, 56}};
    for (const Need& n : kNeeds) {
      if ((p.castling_ & n.right) == 0) continue;
      const bool king_ok = p.piece_on(Square(n.king)) == Piece{n.color, PieceType::kKing};
      const bool rook_ok = p.piece_on(Square(n.rook)) == Piece{n.color, PieceType::kRook};
      if (!king_ok || !rook_ok) {
        return fen_fail(FenErrorCode::kCastling, field,
                        "right '" + std::string(1, n.letter) + "' needs the " +
                            std::string(to_string(n.color)) + " king on " +
                            Square(n.king).to_string() + " and a rook on " +
                            Square(n.rook).to_string() + " (" +
                            (king_ok ? "no rook there" : "the king is not there") + ")");
      }
    }
    p.key_ ^= g_tables.z_castling[p.castling_];
  }

  // Field 4: en passant target square.
  {
    const std::string field = "4 (en passant)";
    const std::string_view e = fields[3];
    if (e != "-") {
      const auto sq = Square::parse(e);
      if (!sq)
        return fen_fail(FenErrorCode::kEnPassant, field,
                        quoted(e) + " is not '-' or a square like e3");
      const Color mover = ~p.side_;  // the side that just pushed
      const int want_rank = mover == Color::kWhite ? 2 : 5;
      if (sq->rank() != want_rank)
        return fen_fail(FenErrorCode::kEnPassant, field,
                        quoted(e) + " must be on rank " + std::to_string(want_rank + 1) + " when " +
                            std::string(to_string(p.side_)) + " is to move");
      const int pawn_sq = mover == Color::kWhite ? sq->index() + 8 : sq->index() - 8;
      const int origin = mover == Color::kWhite ? sq->index() - 8 : sq->index() + 8;
      if (p.piece_on(Square(pawn_sq)) != Piece{mover, PieceType::kPawn})
        return fen_fail(FenErrorCode::kEnPassant, field,
                        quoted(e) + " needs a " + std::string(to_string(mover)) + " pawn on " +
                            Square(pawn_sq).to_string() + " that has just made a double step");
      if (p.piece_on(*sq) || p.piece_on(Square(origin)))
        return fen_fail(FenErrorCode::kEnPassant, field,
                        quoted(e) + " is impossible: " + sq->to_string() + " and " +
                            Square(origin).to_string() + " must be empty after a double pawn step");
      p.ep_ = static_cast<uint8_t>(sq->index());
    }
  }

  // Fields 5 and 6: counters (optional as a pair).
  if (fields.size() == 6) {
    const auto half = parse_counter(fields[4]);
    if (!half || *half > 65535)
      return fen_fail(FenErrorCode::kHalfmoveClock, "5 (halfmove clock)",
                      quoted(fields[4]) + " is not an integer in 0..65535");
    if (p.ep_ != 64 && *half != 0)
      return fen_fail(
          FenErrorCode::kHalfmoveClock, "5 (halfmove clock)",
          quoted(fields[4]) + " must be 0 when an en passant square is set (a pawn just moved)");
    const auto full = parse_counter(fields[5]);
    if (!full || *full < 1 || *full > 65535)
      return fen_fail(FenErrorCode::kFullmoveNumber, "6 (fullmove number)",
                      quoted(fields[5]) + " is not an integer in 1..65535");
    p.halfmove_ = static_cast<uint16_t>(*half);
    p.fullmove_ = static_cast<uint16_t>(*full);
  }

  // Cross-field rules: the side not to move may not be in check; at most two checkers.
  {
    const Color them = ~p.side_;
    const int their_king = A::king_square(p, them);
    const Bitboard attackers =
        A::attackers_to(p, their_king, p.occupied()) & A::by_color(p, p.side_);
    if (attackers != 0)
      return fail(FenErrorCode::kCheck, "FEN fields 1-2: " + std::string(to_string(them)) +
                                            " (not to move) is in check by " +
                                            Square(detail::lsb(attackers)).to_string() +
                                            "; impossible position");
    const Bitboard checkers = A::checkers(p);
    if (detail::popcount(checkers) > 2)
      return fail(FenErrorCode::kCheck, "FEN fields 1-2: " + std::string(to_string(p.side_)) +
                                            " is in check by " +
                                            std::to_string(detail::popcount(checkers)) +
                                            " pieces (no move can give more than a double check)");
  }
  if (p.side_ == Color::kBlack) p.key_ ^= g_tables.z_black_to_move;
  return p;
}

std::string Position::to_fen() const {
  std::string s;
  for (int rank = 7; rank >= 0; --rank) {
    int empty = 0;
    for (int file = 0; file < 8; ++file) {
      const auto piece = piece_on(Square::at(file, rank));
      if (!piece) {
        ++empty;
        continue;
      }
      if (empty > 0) s += static_cast<char>('0' + empty);
      empty = 0;
      s += piece->to_char();
    }
    if (empty > 0) s += static_cast<char>('0' + empty);
    if (rank > 0) s += '/';
  }
  s += side_ == Color::kWhite ? " w " : " b ";
  if (castling_ == 0) {
    s += '-';
  } else {
    if ((castling_ & kWhiteKingside) != 0) s += 'K';
    if ((castling_ & kWhiteQueenside) != 0) s += 'Q';
    if ((castling_ & kBlackKingside) != 0) s += 'k';
    if ((castling_ & kBlackQueenside) != 0) s += 'q';
  }
  s += ' ';
  s += ep_ == 64 ? std::string("-") : Square(ep_).to_string();
  s += ' ' + std::to_string(halfmove_) + ' ' + std::to_string(fullmove_);
  return s;
}

std::optional<Piece> Position::piece_on(Square s) const {
  const int code = board_[static_cast<size_t>(s.index())];
  if (code == kNoPiece) return std::nullopt;
  return Piece{static_cast<Color>(code / 6), static_cast<PieceType>(code % 6)};
}

std::optional<Square> Position::en_passant_square() const {
  if (ep_ == 64) return std::nullopt;
  return Square(ep_);
}

bool Position::in_check() const { return A::checkers(*this) != 0; }

namespace {

Move to_public(detail::Move16 m) {
  Move out{Square(detail::m_from(m)), Square(detail::m_to(m)), std::nullopt};
  const int flag = detail::m_flag(m);
  if (flag >= detail::kPromoKnight && flag <= detail::kPromoQueen)
    out.promotion = static_cast<PieceType>(flag);
  return out;
}

std::optional<detail::Move16> find_legal(const Position& p, const Move& m) {
  detail::MoveList list;
  detail::legal_moves(p, list);
  for (detail::Move16 x : list) {
    if (to_public(x) == m) return x;
  }
  return std::nullopt;
}

}  // namespace

std::vector<Move> Position::legal_moves() const {
  detail::MoveList list;
  detail::legal_moves(*this, list);
  std::vector<Move> out;
  out.reserve(static_cast<size_t>(list.size));
  for (detail::Move16 m : list) out.push_back(to_public(m));
  return out;
}

bool Position::is_legal(const Move& m) const { return find_legal(*this, m).has_value(); }

Position Position::play(const Move& m) const {
  const auto m16 = find_legal(*this, m);
  CHESSARM_ASSERT_MSG(m16.has_value(), "Position::play: illegal move (check is_legal first)");
  Position next = *this;
  A::do_move(next, *m16);
  return next;
}

MoveInfo Position::classify(const Move& m) const {
  const auto m16 = find_legal(*this, m);
  CHESSARM_ASSERT_MSG(m16.has_value(), "Position::classify: illegal move");
  const int flag = detail::m_flag(*m16);
  MoveInfo info{};
  info.moved = *piece_on(m.from);
  if (flag == detail::kEnPassant) {
    info.en_passant = true;
    const Square victim(side_ == Color::kWhite ? m.to.index() - 8 : m.to.index() + 8);
    info.captured = piece_on(victim);
    info.captured_square = victim;
  } else if (auto cap = piece_on(m.to)) {
    info.captured = cap;
    info.captured_square = m.to;
  }
  if (flag == detail::kCastle) {
    info.castling = true;
    const bool kingside = m.to.index() > m.from.index();
    info.rook_from = Square(kingside ? m.from.index() + 3 : m.from.index() - 4);
    info.rook_to = Square(kingside ? m.from.index() + 1 : m.from.index() - 1);
  }
  info.promotion = m.promotion;
  Position next = *this;
  A::do_move(next, *m16);
  info.gives_check = next.in_check();
  return info;
}

uint64_t Position::zobrist() const {
  uint64_t key = key_;
  if (ep_ != 64) {
    detail::MoveList list;
    detail::legal_moves(*this, list);
    for (detail::Move16 m : list) {
      if (detail::m_flag(m) == detail::kEnPassant) {
        key ^= g_tables.z_ep_file[ep_ & 7];
        break;
      }
    }
  }
  return key;
}

bool Position::insufficient_material() const {
  if ((by_type_[0] | by_type_[3] | by_type_[4]) != 0) return false;
  const Bitboard knights = by_type_[1];
  const Bitboard bishops = by_type_[2];
  const int minors = detail::popcount(knights | bishops);
  if (minors <= 1) return true;
  if (knights != 0) return false;
  return (bishops & detail::kDarkSquares) == 0 || (bishops & ~detail::kDarkSquares) == 0;
}

bool operator==(const Position& a, const Position& b) {
  return a.board_ == b.board_ && a.side_ == b.side_ && a.castling_ == b.castling_ &&
         a.ep_ == b.ep_ && a.halfmove_ == b.halfmove_ && a.fullmove_ == b.fullmove_;
}

}  // namespace chessarm::board
