find_package(GTest REQUIRED)
include(GoogleTest)

# meshprep_test_support (analytic shapes, process helpers) is defined in tests/support/.

set(MESHPREP_SHARED_MESHES "${PROJECT_SOURCE_DIR}/../shared/data/meshes" CACHE PATH
    "Folder of real test meshes; tests that need it skip when it is absent")

# One executable per tests/<module>_test.cpp; each links only what its module needs, so a
# module under construction does not stop the others' tests from building. Without
# MESHPREP_SERVICE the tests that need the service (or run the meshprep binary) are skipped.
function(meshprep_add_test name)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
    return()
  endif()
  if(NOT MESHPREP_SERVICE AND "meshprep_service" IN_LIST ARGN)
    return()
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} meshprep_test_support GTest::gtest_main meshprep_warnings)
  target_compile_definitions(${name} PRIVATE
    MESHPREP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    MESHPREP_SHARED_MESHES="${MESHPREP_SHARED_MESHES}")
  if(TARGET meshprep)
    target_compile_definitions(${name} PRIVATE MESHPREP_BINARY="$<TARGET_FILE:meshprep>")
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

meshprep_add_test(core_test meshprep_core)
meshprep_add_test(buffer_test meshprep_core)
meshprep_add_test(io_test meshprep_io)
meshprep_add_test(clean_test meshprep_pipeline meshprep_io)
meshprep_add_test(quality_test meshprep_pipeline)
meshprep_add_test(decimate_test meshprep_pipeline meshprep_io)
meshprep_add_test(report_test meshprep_report)
meshprep_add_test(config_test meshprep_config)
meshprep_add_test(params_test meshprep_service)
meshprep_add_test(service_test meshprep_service)
meshprep_add_test(cli_test meshprep_service)
meshprep_add_test(integration_test meshprep_service)
meshprep_add_test(serve_test meshprep_service)
meshprep_add_test(features_test meshprep_pipeline meshprep_io)
meshprep_add_test(blends_test meshprep_pipeline meshprep_io)
meshprep_add_test(resample_blends_test meshprep_pipeline meshprep_io)
meshprep_add_test(curvature_test meshprep_pipeline)
meshprep_add_test(batch_test meshprep_service)
meshprep_add_test(remesh_test meshprep_pipeline meshprep_io)
meshprep_add_test(remesh_strip_test meshprep_pipeline)
meshprep_add_test(csg_test meshprep_pipeline meshprep_io)
meshprep_add_test(isosurface_test meshprep_pipeline meshprep_io)
meshprep_add_test(wrap_test meshprep_pipeline meshprep_io)
meshprep_add_test(volume_test meshprep_pipeline meshprep_io)
meshprep_add_test(csg_parse_test meshprep_config meshprep_pipeline)
meshprep_add_test(jobs_test meshprep_service)
meshprep_add_test(measurement_test meshprep_service)
meshprep_add_test(outputs_test meshprep_service)
if(MESHPREP_SERVICE)
  add_subdirectory(slurm)  # the Slurm array test; skipped unless MESHPREP_SLURM_TEST=1
endif()

if(MESHPREP_FUZZ)
  add_subdirectory(fuzz)
endif()
