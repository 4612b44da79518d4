# The libraries as an installable CMake package: `find_package(meshprep)` gives meshprep::core,
# meshprep::params, meshprep::pipeline, meshprep::io and meshprep::config (static). In this tree
# the same names are aliases, so a consumer's CMake reads alike in-tree and installed.
# Headers keep their source layout under include/meshprep/ ("pipeline/core/mesh.h").
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(MESHPREP_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/meshprep CACHE STRING
    "Where meshprepConfig.cmake is installed, relative to the prefix")

set(_meshprep_exported)
foreach(_lib core params pipeline io config)
  if(TARGET meshprep_${_lib})
    add_library(meshprep::${_lib} ALIAS meshprep_${_lib})
    set_target_properties(meshprep_${_lib} PROPERTIES EXPORT_NAME ${_lib})
    list(APPEND _meshprep_exported meshprep_${_lib})
  endif()
endforeach()

install(TARGETS ${_meshprep_exported} EXPORT meshprepTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT meshprepTargets NAMESPACE meshprep:: DESTINATION ${MESHPREP_INSTALL_CMAKEDIR})

# Public headers: those directly in pipeline/, io/ and config/, and the core's (private ones live
# in subfolders: a stage's folder, io/detail/, config/detail/).
file(GLOB _pipeline_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/pipeline/*.h)
file(GLOB _core_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/pipeline/core/*.h)
file(GLOB _io_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/io/*.h)
file(GLOB _config_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/config/*.h)
set(_include_dir ${CMAKE_INSTALL_INCLUDEDIR}/meshprep)
install(FILES ${_pipeline_headers} DESTINATION ${_include_dir}/pipeline)
install(FILES ${_core_headers} ${PROJECT_BINARY_DIR}/generated/pipeline/core/version.h
        DESTINATION ${_include_dir}/pipeline/core)
install(FILES ${_io_headers} DESTINATION ${_include_dir}/io)
install(FILES ${_config_headers} DESTINATION ${_include_dir}/config)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/meshprepConfig.cmake.in
  ${PROJECT_BINARY_DIR}/meshprepConfig.cmake INSTALL_DESTINATION ${MESHPREP_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/meshprepConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/meshprepConfig.cmake ${PROJECT_BINARY_DIR}/meshprepConfigVersion.cmake
        DESTINATION ${MESHPREP_INSTALL_CMAKEDIR})
