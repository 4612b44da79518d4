# Shapes with known answers (boxes, cylinders, spheres, tori, aliased and CSG shapes), generated
# in code, shared by the tests and the benchmarks: every tests/support/*.cpp.
file(GLOB _support_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(meshprep_test_support STATIC ${_support_sources})
target_link_libraries(meshprep_test_support PUBLIC meshprep_core nlohmann_json::nlohmann_json PRIVATE meshprep_warnings)
