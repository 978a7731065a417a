# (planner: targets added as the module lands)
