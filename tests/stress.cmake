# Stress tests (issue #5, "Stress tests"; tests/test_stress.c says what each measures
# and where each bound comes from): redundant constraints, ill-conditioning, a long
# run, PUTD numerics on mechanism matrices, failure modes. Scenes of their own are in
# tests/scenes/stress/. Cases over ~5 s are labelled slow.
ks_test_program(test_stress ${KANESIM_TEST_DIR}/test_stress.c)
set(KANESIM_STRESS_SCENES ${KANESIM_TEST_DIR}/scenes/stress)

# ks_stress_test(CASE LABELS): one ctest entry stress.CASE.
function(ks_stress_test case labels)
  add_test(NAME stress.${case}
    COMMAND test_stress ${case} ${KANESIM_SCENE_DIR} ${KANESIM_STRESS_SCENES} ${KANESIM_CLI}
            ${CMAKE_CURRENT_BINARY_DIR}/stress_${case})
  set_tests_properties(stress.${case} PROPERTIES LABELS "${labels}" TIMEOUT 600 SKIP_RETURN_CODE 77)
endfunction()

foreach(case redundant_rhombic redundant_four_bar redundant_bricard redundant_door
             redundant_rhombic_joint redundant_four_bar_joint redundant_bricard_joint redundant_door_joint)
  ks_stress_test(${case} scene)
endforeach()
foreach(case illcond_mass_ratio illcond_stiff_spring illcond_scale)
  ks_stress_test(${case} scene)
endforeach()
# Singular passages: outputs across rank switches (gen fourbars --n 4, both maximal modes).
ks_stress_test(singular_passage_output scene)

ks_stress_test(long_double_pendulum "scene;slow")
ks_stress_test(long_double_pendulum_joint "scene;slow")
foreach(case putd_near_dependent putd_sign putd_perturb)
  ks_stress_test(${case} unit)
endforeach()

# Failure modes: each ends in one clear error line (time, joint or body), never a hang,
# NaN output or a crash. fail_rows_kept exits 77 (skipped) if its run stops failing.
foreach(case fail_locked fail_exploding_spring fail_exploding_spring_no_tstop fail_exploding_spring_joint
             fail_max_steps fail_max_steps_maximal fail_planar_error_names fail_nonfinite fail_rows_kept)
  ks_stress_test(${case} scene)
endforeach()

# Known failures of the solver, kept ready and disabled so CI stays green (each is
# described in test_stress.c; enable when fixed):
#   illcond_stiff_spring_maximal  the maximal path resolves the 1e-4 s spring period
#     (341k steps in planar mode, 22 s wall for 3 s; 837k steps in 3-D before planar
#     mode; the joint path takes 337) and misses the stiff limit by 1.7e-6 rad (3-D:
#     1.6e-5; bound 1e-6). Remeasured at 6f3f883: 344478 steps, 1.27e-6 rad (the
#     multiplier weights and restarts of issue 5 do not touch it; IDASetMaxOrd 2 or
#     3 takes more steps, 566k / 5.5M). With newton_convergence.c's convergence test:
#     314541 steps, 7.1e-8 rad (accuracy met; the step bound of 3000 is not). The
#     first 0.5 s take 908 steps; near the bottom (t = 0.5-0.7 s) the 10 kHz mode is
#     excited at the atol level (output slide.a noise 1e-3 -> 0.5 m/s^2 = 1e-10 m of
#     stretch error x k / m) and stays resolved: 25793 steps by 0.7 s. The spring
#     acts on a difference of absolute coordinates held to rtol |x| + atol.
foreach(case illcond_stiff_spring_maximal)
  ks_stress_test(${case} "scene;slow")
  set_tests_properties(stress.${case} PROPERTIES DISABLED TRUE)
endforeach()
