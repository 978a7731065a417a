# (whole-flow tests)
