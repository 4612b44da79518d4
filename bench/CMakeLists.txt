# Benchmarks against peers on this machine (-DMESHPREP_BENCH=ON; bench/run.sh builds and runs them).
find_package(meshoptimizer REQUIRED)

# One executable per bench/*_bench.cpp; each may use io/, pipeline/, the test shapes and the peer libraries.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(_src IN LISTS _benches)
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE meshprep_io meshprep_pipeline meshprep_test_support meshoptimizer::meshoptimizer meshprep_warnings)
endforeach()
# Not a *_bench (run.sh runs those without arguments): writes a mesh's detected or resampled blends
# as a face-coloured PLY for scripts/render_ply.py (the pictures in docs/images/).
add_executable(blend_picture ${CMAKE_CURRENT_SOURCE_DIR}/blend_picture.cpp)
target_link_libraries(blend_picture PRIVATE meshprep_io meshprep_pipeline meshprep_warnings)
# The decimation bench also runs OpenMesh's Decimater, and reads fandisk from the shared meshes.
if(TARGET decimate_bench)
  target_link_libraries(decimate_bench PRIVATE OpenMeshTools)
  target_compile_definitions(decimate_bench PRIVATE MESHPREP_SHARED_MESHES_DIR="${PROJECT_SOURCE_DIR}/../shared/data/meshes")
endif()
# The remesh bench runs CGAL's isotropic_remeshing side by side (libcgal-dev, header-only).
if(TARGET remesh_bench)
  find_package(CGAL REQUIRED)
  target_link_libraries(remesh_bench PRIVATE CGAL::CGAL)
  target_compile_definitions(remesh_bench PRIVATE MESHPREP_SHARED_MESHES_DIR="${PROJECT_SOURCE_DIR}/../shared/data/meshes")
endif()
# The isosurface/wrap bench runs OpenVDB's meshToLevelSet + volumeToMesh side by side (libopenvdb-dev).
if(TARGET isosurface_bench)
  list(APPEND CMAKE_MODULE_PATH /usr/lib/x86_64-linux-gnu/cmake/OpenVDB)
  find_package(OpenVDB REQUIRED)
  target_link_libraries(isosurface_bench PRIVATE OpenVDB::openvdb)
  target_compile_definitions(isosurface_bench PRIVATE MESHPREP_SHARED_MESHES_DIR="${PROJECT_SOURCE_DIR}/../shared/data/meshes")
endif()
# The blend-resampling bench runs CGAL's isotropic_remeshing as the third row and reads the wheel
# part from the shared meshes.
if(TARGET resample_blends_bench)
  find_package(CGAL REQUIRED)
  target_link_libraries(resample_blends_bench PRIVATE CGAL::CGAL)
  target_compile_definitions(resample_blends_bench PRIVATE MESHPREP_SHARED_MESHES_DIR="${PROJECT_SOURCE_DIR}/../shared/data/meshes")
endif()
