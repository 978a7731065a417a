#pragma once
// Internal: bitboard attack tables. Sliding attacks use "fancy" magic bitboards (Pradyumna
// Kannan, "Magic Move-Bitboard Generation in Computer Chess", 2007; Chess Programming Wiki
// "Magic Bitboards"): the magic multipliers are searched at start-up with a fixed-seed
// generator (no tables copied from elsewhere), so the result is identical on every run.

#include <bit>
#include <cstdint>

namespace chessarm::board::detail {

using Bitboard = uint64_t;

constexpr Bitboard kFileA = 0x0101010101010101ULL;
constexpr Bitboard kFileH = kFileA << 7;
constexpr Bitboard kRank1 = 0xFFULL;
constexpr Bitboard kRank2 = kRank1 << 8;
constexpr Bitboard kRank3 = kRank1 << 16;
constexpr Bitboard kRank6 = kRank1 << 40;
constexpr Bitboard kRank7 = kRank1 << 48;
constexpr Bitboard kRank8 = kRank1 << 56;
constexpr Bitboard kDarkSquares = 0xAA55AA55AA55AA55ULL;  // a1 is dark

constexpr Bitboard bit(int s) { return Bitboard{1} << s; }
inline int lsb(Bitboard b) { return std::countr_zero(b); }
inline int pop_lsb(Bitboard& b) {
  const int s = std::countr_zero(b);
  b &= b - 1;
  return s;
}
inline int popcount(Bitboard b) { return std::popcount(b); }
inline bool more_than_one(Bitboard b) { return (b & (b - 1)) != 0; }

struct Magic {
  Bitboard mask;
  Bitboard magic;
  const Bitboard* attacks;
  unsigned shift;
  unsigned index(Bitboard occupied) const {
    return static_cast<unsigned>(((occupied & mask) * magic) >> shift);
  }
};

struct Tables {
  Magic rook[64];
  Magic bishop[64];
  Bitboard knight[64];
  Bitboard king[64];
  Bitboard pawn[2][64];      // squares attacked by a pawn of colour c on s
  Bitboard between[64][64];  // squares strictly between two aligned squares, else 0
  Bitboard line[64][64];     // the full line through two aligned squares, else 0
  // Zobrist keys: [piece code 0..11][square], castling rights 0..15, en passant file, side.
  uint64_t z_piece[12][64];
  uint64_t z_castling[16];
  uint64_t z_ep_file[8];
  uint64_t z_black_to_move;
};

extern Tables g_tables;

/// Fills g_tables once (thread-safe); every Position constructor calls it.
void init_tables();

inline Bitboard rook_attacks(int s, Bitboard occupied) {
  const Magic& m = g_tables.rook[s];
  return m.attacks[m.index(occupied)];
}
inline Bitboard bishop_attacks(int s, Bitboard occupied) {
  const Magic& m = g_tables.bishop[s];
  return m.attacks[m.index(occupied)];
}
inline Bitboard queen_attacks(int s, Bitboard occupied) {
  return rook_attacks(s, occupied) | bishop_attacks(s, occupied);
}

}  // namespace chessarm::board::detail
