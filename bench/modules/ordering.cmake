# KLU orderings (metis | amd | colamd | natural, BTF on and off) on the
# Newton matrix of chains and ladders, N = 10^2 .. 10^5 (issue #4):
#   build/bench/bench_ordering --table bench/results/ordering.md
# Ladders come from `kanesim gen ladder` (the CLI built here); a case whose
# model cannot be built within --limit seconds is reported as not measured.
ks_module_study(bench_ordering ${CMAKE_CURRENT_LIST_DIR}/bench_ordering.c)
target_compile_definitions(bench_ordering PRIVATE KS_CLI_PATH="$<TARGET_FILE:kanesim_cli>")
