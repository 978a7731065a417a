# Google Benchmark programs (built with -DCHESSARM_BENCH=ON). One chessarm_add_bench() per
# program; CI smoke-runs each with --benchmark_min_time=0.001 (.ci/run).
