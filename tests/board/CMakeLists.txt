# (tests for board)
