# (tests for engine-bridge)
