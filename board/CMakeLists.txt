# (board: targets added as the module lands)
