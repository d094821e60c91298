# MJCF import (lib/src/scene/mjcf.c; FORMAT.md "URDF and MJCF models"): the
# four-bar closed by <equality><connect> against its hand-written JSON scene,
# its closure and closure load, `kanesim convert`, malformed models, the
# warnings, and the importers' details (1000-deep nesting, names, inertia from
# geoms, orientations, the extension elements) in test_xml_models.c.
foreach(case mjcf_fourbar mjcf_closure convert mjcf_bad mjcf_warnings)
  add_test(NAME mjcf.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/test_xml_models.sh ${KANESIM_CLI} ${KANESIM_TEST_DIR}/scenes
            ${CMAKE_CURRENT_BINARY_DIR}/xml_${case} ${case})
  set_tests_properties(mjcf.${case} PROPERTIES LABELS scene)
endforeach()

ks_test_program(test_xml_models ${KANESIM_TEST_DIR}/test_xml_models.c)
add_test(NAME mjcf.importers COMMAND test_xml_models)
set_tests_properties(mjcf.importers PROPERTIES LABELS unit)

# Default classes, several joints in one body, <include> (test_mjcf_import.sh): each model against
# one writing the same scene out in full, and the refusals.
foreach(case defaults defaults_bad multi_joint multi_joint_bad include include_bad)
  add_test(NAME mjcf.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/test_mjcf_import.sh ${KANESIM_CLI} ${KANESIM_TEST_DIR}/scenes/mjcf
            ${CMAKE_CURRENT_BINARY_DIR}/mjcf_${case} ${case})
  set_tests_properties(mjcf.${case} PROPERTIES LABELS scene)
endforeach()
