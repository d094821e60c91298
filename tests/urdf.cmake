# URDF import (lib/src/scene/urdf.c; FORMAT.md "URDF and MJCF models"): the
# double pendulum against its hand-written JSON scene, malformed models, the
# warnings, and the importer's details in test_xml_models.c.
foreach(case urdf_pendulum urdf_bad urdf_warnings)
  add_test(NAME urdf.${case}
    COMMAND sh ${KANESIM_TEST_DIR}/test_xml_models.sh ${KANESIM_CLI} ${KANESIM_TEST_DIR}/scenes
            ${CMAKE_CURRENT_BINARY_DIR}/xml_${case} ${case})
  set_tests_properties(urdf.${case} PROPERTIES LABELS scene)
endforeach()
