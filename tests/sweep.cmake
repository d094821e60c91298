# kanesim sweep (issue 19 item 3), tests/sweep/test_sweep.sh: 8 cases through GNU parallel
# collected against known answers with --resume (sweep.parallel), failed cases as rows with
# their error and a non-zero exit (sweep.failure), random samples (sweep.samples), the example
# specs of bench/sweeps (sweep.examples), spec errors and the help (sweep.errors), and the same
# 8 cases as a SLURM job array on a one-node cluster the test starts and stops itself
# (sweep.slurm: slurm-wlm and munge, as root; it fails, never skips, when it cannot). Each in
# its own directory; the cluster on a free port pair.
foreach(case parallel failure samples examples errors slurm)
  add_test(NAME sweep.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/sweep/test_sweep.sh ${KANESIM_CLI} ${KANESIM_TEST_DIR}/sweep
            ${CMAKE_CURRENT_BINARY_DIR}/sweep_${case} ${case})
  set_tests_properties(sweep.${case} PROPERTIES LABELS scene TIMEOUT 120)
endforeach()
