# kanesim view (issue 18 item 4; tests/view/test_view.py, Python 3's standard library only):
# view.browser loads the pages in headless Chromium (Debian chromium; software WebGL, no network):
# console clean, two times differ, the mechanism where the run says (pixel probes, 2-D and 3-D);
# skipped (exit 77) without chromium. view.errors: the refusals, one error line naming the file;
# view.models: pages of JSON, URDF, MJCF and gen: models from CSV and HDF5 runs, 2-D and 3-D.
find_program(KANESIM_CHROMIUM NAMES chromium chromium-browser PATHS /usr/bin DOC "headless browser for view.browser")
find_program(KANESIM_VIEW_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT KANESIM_CHROMIUM)
  set(KANESIM_CHROMIUM /usr/bin/chromium)
endif()
add_test(NAME view.browser
  COMMAND ${KANESIM_VIEW_PYTHON} ${KANESIM_TEST_DIR}/view/test_view.py browser ${KANESIM_CLI} ${KANESIM_CHROMIUM}
          ${KANESIM_SCENE_DIR} ${KANESIM_TEST_DIR} ${CMAKE_CURRENT_BINARY_DIR}/view_browser)
set_tests_properties(view.browser PROPERTIES LABELS scene SKIP_RETURN_CODE 77 TIMEOUT 120)
foreach(case errors models)
  add_test(NAME view.${case}
    COMMAND ${KANESIM_VIEW_PYTHON} ${KANESIM_TEST_DIR}/view/test_view.py ${case} ${KANESIM_CLI}
            ${KANESIM_SCENE_DIR} ${KANESIM_TEST_DIR} ${CMAKE_CURRENT_BINARY_DIR}/view_${case})
  set_tests_properties(view.${case} PROPERTIES LABELS scene)
endforeach()
