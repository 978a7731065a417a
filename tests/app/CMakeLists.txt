# (tests for the chessarm CLI and game loop)
