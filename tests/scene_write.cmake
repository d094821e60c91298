# ks_scene_write_json (lib/src/scene/scene_write.c, `kanesim convert`): every
# app scene and every URDF / MJCF test model written as JSON loads back as the
# same scene, bit for bit, and writes the same text again.
ks_test_program(test_scene_write ${KANESIM_TEST_DIR}/test_scene_write.c)
file(GLOB _ks_write_scenes CONFIGURE_DEPENDS ${KANESIM_SCENE_DIR}/*.json
     ${KANESIM_TEST_DIR}/scenes/urdf/*.urdf ${KANESIM_TEST_DIR}/scenes/urdf/*.json
     ${KANESIM_TEST_DIR}/scenes/mjcf/*.xml ${KANESIM_TEST_DIR}/scenes/mjcf/*.json
     ${KANESIM_TEST_DIR}/scenes/write/*.json)
add_test(NAME scene_write.round_trip COMMAND test_scene_write ${_ks_write_scenes})
set_tests_properties(scene_write.round_trip PROPERTIES LABELS unit)
