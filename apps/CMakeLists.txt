# The kanesim command-line tool. The default scene is embedded at build time.
set(KANESIM_DEFAULT_SCENE ${CMAKE_CURRENT_SOURCE_DIR}/scenes/rhombic_linkage.json)
set(KANESIM_EMBED_C ${CMAKE_CURRENT_BINARY_DIR}/embedded_scene.c)
add_custom_command(OUTPUT ${KANESIM_EMBED_C}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${KANESIM_DEFAULT_SCENE} -DOUTPUT=${KANESIM_EMBED_C}
          -DSYMBOL=ks_embedded_scene_json -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${KANESIM_DEFAULT_SCENE} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding the default scene")
file(GLOB KANESIM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
add_executable(kanesim_cli ${KANESIM_APP_SOURCES} ${KANESIM_EMBED_C})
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
