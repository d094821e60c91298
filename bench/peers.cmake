# Peers side by side (issue 6): the gen-chain planar chain and the rhombic
# linkage in Simbody, MuJoCo and kanesim (bench/peers/README.md; run with
# bench/peers/run.sh). Built only when Debian's libsimbody-dev or
# libmujoco-dev is installed; otherwise nothing here is built and the normal
# build and tests are unaffected; when installed they are still left out of
# `all` (EXCLUDE_FROM_ALL) and built only by name, as run.sh does. C++ is
# enabled only for the Simbody peer.
option(KANESIM_PEERS "Build the peer benchmarks when Simbody / MuJoCo are installed" ON)
if(KANESIM_PEERS)
  find_package(Simbody CONFIG QUIET)
  find_path(KANESIM_MUJOCO_INCLUDE mujoco/mujoco.h)
  find_library(KANESIM_MUJOCO_LIBRARY mujoco)
  set(_peers_dir ${CMAKE_CURRENT_SOURCE_DIR}/peers)
  if(Simbody_FOUND OR (KANESIM_MUJOCO_INCLUDE AND KANESIM_MUJOCO_LIBRARY))
    ks_bench_program(peer_kanesim ${_peers_dir}/peer_kanesim.c)
    target_link_libraries(peer_kanesim PRIVATE m)
    set_target_properties(peer_kanesim PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
  if(KANESIM_MUJOCO_INCLUDE AND KANESIM_MUJOCO_LIBRARY)
    ks_bench_program(peer_mujoco ${_peers_dir}/peer_mujoco.c)
    target_include_directories(peer_mujoco PRIVATE ${KANESIM_MUJOCO_INCLUDE})
    target_link_libraries(peer_mujoco PRIVATE ${KANESIM_MUJOCO_LIBRARY} m)
    set_target_properties(peer_mujoco PROPERTIES EXCLUDE_FROM_ALL ON)
  endif()
  if(Simbody_FOUND)
    enable_language(CXX)
    add_executable(peer_simbody ${_peers_dir}/peer_simbody.cpp)
    set_target_properties(peer_simbody PROPERTIES CXX_STANDARD 14 CXX_STANDARD_REQUIRED ON EXCLUDE_FROM_ALL ON
                          RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
    target_include_directories(peer_simbody PRIVATE ${Simbody_INCLUDE_DIR} ${PROJECT_SOURCE_DIR}/lib/include)
    # kanesim for the exact solution of eq. 83 only
    target_link_libraries(peer_simbody PRIVATE ${Simbody_LIBRARIES} kanesim)
    target_compile_options(peer_simbody PRIVATE -Wall -Wextra -Wno-unused-parameter)
  endif()
endif()
