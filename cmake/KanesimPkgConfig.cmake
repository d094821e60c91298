# kanesim_pkg_config(OUT): write kanesim.pc to OUT.
#   pkg-config --cflags --libs kanesim            the shared library (its dependencies are its own)
#   pkg-config --static --cflags --libs kanesim   libkanesim.a: Libs.private and Requires.private
#                                                 add every library it needs
# The file is relocatable: prefix is found from the file's own place
# (${pcfiledir}), so `cmake --install build --prefix P` works for any P.
# Libs.private comes from the libraries the library links (KANESIM_DEPENDENCIES,
# lib/CMakeLists.txt), followed through the imported targets as -lNAME; jansson
# has its own pkg-config file and goes to Requires.private.

# The link name of a library file or name (/usr/lib/libklu.so.1 -> klu, gomp -> gomp).
function(_kanesim_pc_lib_name item out)
  get_filename_component(name "${item}" NAME)
  string(REGEX REPLACE "^lib" "" name "${name}")
  string(REGEX REPLACE "\\.(so|a)(\\..*)?$" "" name "${name}")
  set(${out} ${name} PARENT_SCOPE)
endfunction()

# Append to the list named by var (not "flags" or "item") the -lNAME flags of
# item (a target, a path, a name): its own first, then those of what it links.
function(_kanesim_pc_collect item var)
  set(flags ${${var}})
  set(links "")
  string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" item "${item}")
  if(item MATCHES "^\\$<" OR item STREQUAL "" OR item MATCHES "^PkgConfig::")
    # other generator expressions: none in our dependencies; pkg-config targets: Requires.private
  elseif(TARGET ${item})
    get_target_property(aliased ${item} ALIASED_TARGET)
    if(aliased)
      set(item ${aliased})
    endif()
    get_target_property(type ${item} TYPE)
    if(NOT type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(loc ${item} IMPORTED_LOCATION)
      if(NOT loc)
        get_target_property(configs ${item} IMPORTED_CONFIGURATIONS)
        if(configs)
          list(GET configs 0 config)
          get_target_property(loc ${item} IMPORTED_LOCATION_${config})
        endif()
      endif()
      if(loc)
        _kanesim_pc_lib_name("${loc}" name)
        list(APPEND flags -l${name})
      endif()
    endif()
    get_target_property(links ${item} INTERFACE_LINK_LIBRARIES)
    if(NOT links)
      set(links "")
    endif()
  elseif(item MATCHES "^-")
    list(APPEND flags ${item})
  else()
    _kanesim_pc_lib_name("${item}" name)
    list(APPEND flags -l${name})
  endif()
  set(${var} ${flags}) # seen by the calls below, which set it here
  foreach(l IN LISTS links)
    _kanesim_pc_collect("${l}" ${var})
  endforeach()
  set(${var} ${${var}} PARENT_SCOPE)
endfunction()

function(kanesim_pkg_config out)
  set(libs "")
  foreach(d IN LISTS KANESIM_DEPENDENCIES)
    _kanesim_pc_collect("${d}" libs)
  endforeach()
  # Each library once, at its last place (a library must follow those that use it).
  list(REVERSE libs)
  list(REMOVE_DUPLICATES libs)
  list(REVERSE libs)
  list(JOIN libs " " KANESIM_PC_LIBS_PRIVATE)
  if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
    set(KANESIM_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
    set(KANESIM_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
  else()
    file(RELATIVE_PATH up "/p/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/p")
    string(REGEX REPLACE "/$" "" up "${up}")
    set(KANESIM_PC_PREFIX "\${pcfiledir}/${up}")
    set(KANESIM_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  endif()
  if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(KANESIM_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
  else()
    set(KANESIM_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  endif()
  configure_file(${PROJECT_SOURCE_DIR}/cmake/kanesim.pc.in ${out} @ONLY)
endfunction()
