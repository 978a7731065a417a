#include "bitboard.hpp"

#include <cstdlib>
#include <mutex>
#include <vector>

#include "chessarm/common/assert.hpp"

namespace chessarm::board::detail {

Tables g_tables;

namespace {

// Storage for all rook (102400) and bishop (5248) attack sets of the fancy magic scheme.
Bitboard g_rook_table[0x19000];
Bitboard g_bishop_table[0x1480];

// xorshift64* (Vigna 2016, "An experimental exploration of Marsaglia's xorshift generators").
struct Prng {
  uint64_t s;
  uint64_t next() {
    s ^= s >> 12;
    s ^= s << 25;
    s ^= s >> 27;
    return s * 2685821657736338717ULL;
  }
  uint64_t sparse() { return next() & next() & next(); }
};

constexpr int kRookDirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
constexpr int kBishopDirs[4][2] = {{1, 1}, {1, -1}, {-1, 1}, {-1, -1}};

Bitboard slide(int s, Bitboard occupied, const int (*dirs)[2]) {
  Bitboard result = 0;
  for (int d = 0; d < 4; ++d) {
    int f = s % 8 + dirs[d][0];
    int r = s / 8 + dirs[d][1];
    while (f >= 0 && f < 8 && r >= 0 && r < 8) {
      const int t = r * 8 + f;
      result |= bit(t);
      if ((occupied & bit(t)) != 0) break;
      f += dirs[d][0];
      r += dirs[d][1];
    }
  }
  return result;
}

// Relevant occupancy mask: the rays without their last square (board edge).
Bitboard relevant_mask(int s, const int (*dirs)[2]) {
  Bitboard result = 0;
  for (int d = 0; d < 4; ++d) {
    int f = s % 8 + dirs[d][0];
    int r = s / 8 + dirs[d][1];
    while (f + dirs[d][0] >= 0 && f + dirs[d][0] < 8 && r + dirs[d][1] >= 0 && r + dirs[d][1] < 8) {
      result |= bit(r * 8 + f);
      f += dirs[d][0];
      r += dirs[d][1];
    }
  }
  return result;
}

// Per-rank seeds of the magic search. They only make the start-up search short: each was
// chosen as the best of seeds 1..400 by counting search attempts for that rank with this
// generator (a one-off run of the same search); any seed yields correct magics.
constexpr uint64_t kRookSeeds[8] = {390, 370, 67, 109, 42, 210, 204, 30};
constexpr uint64_t kBishopSeeds[8] = {276, 236, 147, 11, 47, 210, 383, 146};

void init_magics(Magic* magics, Bitboard* table, const int (*dirs)[2], const uint64_t* seeds) {
  Prng prng{seeds[0]};
  Bitboard* next_slot = table;
  std::vector<Bitboard> occupancy(4096);
  std::vector<Bitboard> reference(4096);
  std::vector<int> epoch(4096, 0);
  int attempt = 0;
  for (int s = 0; s < 64; ++s) {
    if (s % 8 == 0) prng = Prng{seeds[s / 8]};
    Magic& m = magics[s];
    m.mask = relevant_mask(s, dirs);
    const int bits = popcount(m.mask);
    m.shift = static_cast<unsigned>(64 - bits);
    m.attacks = next_slot;
    // Carry-Rippler enumeration of every subset of the mask (CPW "Traversing Subsets").
    int size = 0;
    Bitboard b = 0;
    do {
      occupancy[size] = b;
      reference[size] = slide(s, b, dirs);
      ++size;
      b = (b - m.mask) & m.mask;
    } while (b != 0);
    for (;;) {
      do {
        m.magic = prng.sparse();
      } while (popcount((m.magic * m.mask) >> 56) < 6);
      ++attempt;
      bool ok = true;
      for (int i = 0; i < size && ok; ++i) {
        const unsigned idx = m.index(occupancy[i]);
        if (epoch[idx] < attempt) {
          epoch[idx] = attempt;
          next_slot[idx] = reference[i];
        } else if (next_slot[idx] != reference[i]) {
          ok = false;
        }
      }
      if (ok) break;
    }
    next_slot += size;
  }
}

void init_all() {
  Tables& t = g_tables;
  for (int s = 0; s < 64; ++s) {
    const int f = s % 8;
    const int r = s / 8;
    t.knight[s] = t.king[s] = 0;
    t.pawn[0][s] = t.pawn[1][s] = 0;
    constexpr int kKnight[8][2] = {{1, 2},   {2, 1},   {2, -1}, {1, -2},
                                   {-1, -2}, {-2, -1}, {-2, 1}, {-1, 2}};
    for (const auto& d : kKnight) {
      if (f + d[0] >= 0 && f + d[0] < 8 && r + d[1] >= 0 && r + d[1] < 8)
        t.knight[s] |= bit((r + d[1]) * 8 + f + d[0]);
    }
    for (int df = -1; df <= 1; ++df) {
      for (int dr = -1; dr <= 1; ++dr) {
        if ((df != 0 || dr != 0) && f + df >= 0 && f + df < 8 && r + dr >= 0 && r + dr < 8)
          t.king[s] |= bit((r + dr) * 8 + f + df);
      }
    }
    for (int df : {-1, 1}) {
      if (f + df < 0 || f + df > 7) continue;
      if (r < 7) t.pawn[0][s] |= bit((r + 1) * 8 + f + df);
      if (r > 0) t.pawn[1][s] |= bit((r - 1) * 8 + f + df);
    }
  }
  init_magics(t.rook, g_rook_table, kRookDirs, kRookSeeds);
  init_magics(t.bishop, g_bishop_table, kBishopDirs, kBishopSeeds);
  for (int a = 0; a < 64; ++a) {
    for (int b = 0; b < 64; ++b) {
      t.between[a][b] = t.line[a][b] = 0;
      if (a == b) continue;
      for (const auto* dirs : {kRookDirs, kBishopDirs}) {
        auto attacks = [&](int s, Bitboard occ) { return slide(s, occ, dirs); };
        if ((attacks(a, 0) & bit(b)) != 0) {
          t.line[a][b] = (attacks(a, 0) & attacks(b, 0)) | bit(a) | bit(b);
          t.between[a][b] = attacks(a, bit(b)) & attacks(b, bit(a));
        }
      }
    }
  }
  Prng z{0x5A17C0FFEE123457ULL};
  for (auto& piece : t.z_piece) {
    for (auto& key : piece) key = z.next();
  }
  // Castling keys are XORs of one key per right so that updates compose.
  uint64_t right_keys[4];
  for (auto& k : right_keys) k = z.next();
  for (int c = 0; c < 16; ++c) {
    t.z_castling[c] = 0;
    for (int i = 0; i < 4; ++i) {
      if ((c & (1 << i)) != 0) t.z_castling[c] ^= right_keys[i];
    }
  }
  for (auto& k : t.z_ep_file) k = z.next();
  t.z_black_to_move = z.next();
  CHESSARM_ASSERT(rook_attacks(0, 0) == ((kFileA | kRank1) & ~bit(0)));
}

}  // namespace

void init_tables() {
  static std::once_flag once;
  std::call_once(once, init_all);
}

}  // namespace chessarm::board::detail
