# pipeline/core: mesh type, errors, context, parallel helper, Embree wrapper, mesh building.
meshprep_library(meshprep_core ${CMAKE_CURRENT_SOURCE_DIR}/core
  PUBLIC_LINKS meshprep_openmesh embree TBB::tbb spdlog::spdlog Eigen3::Eigen)
target_compile_definitions(meshprep_core PUBLIC MESHPREP_VERSION="${PROJECT_VERSION}")
# pipeline stages and quality metrics: one stage per .h/.cpp pair.
meshprep_library(meshprep_pipeline ${CMAKE_CURRENT_SOURCE_DIR} PUBLIC_LINKS meshprep_core)
# The curvature fit runs in SIMD lanes built for several instruction sets (curvature.cpp); no
# build may contract a*b+c into FMA, so every build gives the same bits.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/curvature.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
