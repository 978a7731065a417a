# board: chess rules (bitboards, FEN, SAN/UCI, PGN) and the physical board geometry.
chessarm_add_module(board
  SOURCES
    src/bitboard.cpp
    src/movegen.cpp
    src/position.cpp
    src/game.cpp
    src/types.cpp
    src/notation.cpp
    src/perft.cpp
    src/pgn.cpp
    src/geometry.cpp
  PUBLIC_DEPS chessarm::common
)
