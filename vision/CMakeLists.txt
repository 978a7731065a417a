# (vision: targets added as the module lands)
