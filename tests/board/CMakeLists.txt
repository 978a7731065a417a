# Tests for board: perft, FEN, rules, notation, PGN, geometry.
chessarm_add_test(board
  SOURCES
    perft_test.cpp
  DEPS chessarm::board
)
