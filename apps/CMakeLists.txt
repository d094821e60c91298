# The kanesim command-line tool. The default scene is embedded at build time.
set(KANESIM_DEFAULT_SCENE ${CMAKE_CURRENT_SOURCE_DIR}/scenes/rhombic_linkage.json)
set(KANESIM_EMBED_C ${CMAKE_CURRENT_BINARY_DIR}/embedded_scene.c)
add_custom_command(OUTPUT ${KANESIM_EMBED_C}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${KANESIM_DEFAULT_SCENE} -DOUTPUT=${KANESIM_EMBED_C}
          -DSYMBOL=ks_embedded_scene_json -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${KANESIM_DEFAULT_SCENE} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding the default scene")
# The viewer's page template (kanesim view), embedded the same way.
set(KANESIM_VIEW_TEMPLATE ${CMAKE_CURRENT_SOURCE_DIR}/viewer/view.html.in)
set(KANESIM_VIEW_C ${CMAKE_CURRENT_BINARY_DIR}/view_template.c)
add_custom_command(OUTPUT ${KANESIM_VIEW_C}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${KANESIM_VIEW_TEMPLATE} -DOUTPUT=${KANESIM_VIEW_C}
          -DSYMBOL=ks_view_template -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${KANESIM_VIEW_TEMPLATE} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding the viewer's page template")
file(GLOB KANESIM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_executable(kanesim_cli ${KANESIM_APP_SOURCES} ${KANESIM_EMBED_C} ${KANESIM_VIEW_C})
# kanesim view: Debian libjs-three's folder (three.min.js, inlined into 3-D pages when they are written;
# --three DIR at run time)
find_path(KANESIM_THREE_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH
  DOC "folder of three.min.js (Debian libjs-three) for kanesim view")
if(NOT KANESIM_THREE_DIR)
  message(STATUS "three.min.js not found (Debian libjs-three): kanesim view's 3-D pages need --three DIR")
  set(_ks_three_dir /usr/share/javascript/three)
else()
  set(_ks_three_dir ${KANESIM_THREE_DIR})
endif()
# kanesim view (view_h5.c reads runs) and sweep --collect -o FILE.h5 (sweep_h5.c writes the table): HDF5
# through the library's loader, lib/src/base/hdf5_load.h (dlopen by the soname lib/CMakeLists.txt sets; an
# internal function, reached because the CLI links the static libkanesim.a), with HDF5's headers
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/view_h5.c ${CMAKE_CURRENT_SOURCE_DIR}/sweep_h5.c PROPERTIES
  INCLUDE_DIRECTORIES "${PROJECT_SOURCE_DIR}/lib/src;${HDF5_INCLUDE_DIRS}")
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cmd_view.c PROPERTIES
  COMPILE_DEFINITIONS KS_THREE_DIR="${_ks_three_dir}")
set_target_properties(kanesim_cli PROPERTIES OUTPUT_NAME kanesim)
target_include_directories(kanesim_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(kanesim_cli PRIVATE KANESIM_VERSION="${PROJECT_VERSION}")
target_link_libraries(kanesim_cli PRIVATE kanesim)
kanesim_warnings(kanesim_cli)

# Installed: the CLI (the library linked in statically, as in the build tree)
# and the example scenes, with the scene-format reference in the doc folder.
include(GNUInstallDirs)
install(TARGETS kanesim_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
file(GLOB KANESIM_APP_SCENES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenes/*.json)
install(FILES ${KANESIM_APP_SCENES} DESTINATION ${CMAKE_INSTALL_DATADIR}/kanesim/scenes)
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/scenes/FORMAT.md ${CMAKE_CURRENT_SOURCE_DIR}/scenes/README.md
  DESTINATION ${CMAKE_INSTALL_DOCDIR})
# the pictures FORMAT.md shows (img/..., made by scenes/img/make.sh)
file(GLOB KANESIM_DOC_PICTURES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scenes/img/*.png
  ${CMAKE_CURRENT_SOURCE_DIR}/scenes/img/*.svg)
install(FILES ${KANESIM_DOC_PICTURES} DESTINATION ${CMAKE_INSTALL_DOCDIR}/img)
