# Small 3-D math (spatial.c): vector and matrix products on exact integers,
# Hamilton products, rotation matrices against Rodrigues' formula and
# identities, quaternion <-> matrix round trips, G(q) against q̇ = ½ q ⊗ (0, ω).
ks_test_program(test_spatial ${KANESIM_TEST_DIR}/test_spatial.c)
add_test(NAME spatial.math COMMAND test_spatial)
set_tests_properties(spatial.math PROPERTIES LABELS unit)
