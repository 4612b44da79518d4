# Shapes with known answers (boxes, cylinders, spheres, tori), generated in code, shared by the
# tests and the benchmarks.
add_library(meshprep_test_support STATIC shapes.cpp process.cpp)
target_link_libraries(meshprep_test_support PUBLIC meshprep_core PRIVATE meshprep_warnings)
