# pipeline/core: mesh type, errors, context, parallel helper, Embree wrapper, mesh building.
meshprep_library(meshprep_core ${CMAKE_CURRENT_SOURCE_DIR}/core
  PUBLIC_LINKS $<BUILD_INTERFACE:meshprep_openmesh> $<INSTALL_INTERFACE:meshprep::openmesh>
               embree TBB::tbb spdlog::spdlog Eigen3::Eigen)
# MESHPREP_VERSION and its parts: pipeline/core/version.h, generated from project(VERSION).
configure_file(core/version.h.in ${PROJECT_BINARY_DIR}/generated/pipeline/core/version.h @ONLY)
target_include_directories(meshprep_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)
target_compile_features(meshprep_core PUBLIC cxx_std_20)  # the headers are C++20, also for users
# pipeline stages and quality metrics: a stage's public header is pipeline/<stage>.h, its
# internals live in pipeline/<stage>/ (grid extraction: pipeline/extract/).
# The parameter tables (pipeline/<stage>/params.cpp) are a library of their own: config/ reads
# and checks jobs with them and builds without the stages.
file(GLOB _param_tables CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/params.cpp)
add_library(meshprep_params STATIC ${_param_tables})
target_link_libraries(meshprep_params PUBLIC meshprep_core PRIVATE $<BUILD_INTERFACE:meshprep_warnings>)
meshprep_library(meshprep_pipeline ${CMAKE_CURRENT_SOURCE_DIR} RECURSE EXCLUDE "/pipeline/core/|/params\\.cpp$"
  PUBLIC_LINKS meshprep_params)
# The curvature fit runs in SIMD lanes built for several instruction sets (features/curvature.cpp); no
# build may contract a*b+c into FMA, so every build gives the same bits.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/features/curvature.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
