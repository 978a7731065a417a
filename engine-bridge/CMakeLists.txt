# (engine-bridge: targets added as the module lands)
