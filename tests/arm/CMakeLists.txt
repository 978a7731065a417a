# (tests for arm)
