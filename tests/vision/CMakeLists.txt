# (tests for vision)
