# meshprep_library(NAME DIR [RECURSE] [EXCLUDE regex] LINKS ...): a static library of DIR/*.cpp
# (with RECURSE, of every .cpp below DIR: a stage's internals live in DIR/<stage>/).
# While a module has no sources yet it is an INTERFACE library, so the tree always configures.
function(meshprep_library name dir)
  cmake_parse_arguments(ARG "RECURSE" "EXCLUDE" "PUBLIC_LINKS" ${ARGN})
  if(ARG_RECURSE)
    file(GLOB_RECURSE _src CONFIGURE_DEPENDS ${dir}/*.cpp)
  else()
    file(GLOB _src CONFIGURE_DEPENDS ${dir}/*.cpp)
  endif()
  if(ARG_EXCLUDE)
    list(FILTER _src EXCLUDE REGEX "${ARG_EXCLUDE}")
  endif()
  if(_src)
    add_library(${name} STATIC ${_src})
    # meshprep_warnings only while building (it is not exported; see cmake/MeshprepInstall.cmake).
    target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_LINKS} PRIVATE $<BUILD_INTERFACE:meshprep_warnings>)
    target_include_directories(${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/meshprep>)
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE ${ARG_PUBLIC_LINKS})
    target_include_directories(${name} INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/meshprep>)
  endif()
endfunction()
