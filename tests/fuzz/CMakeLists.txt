# libFuzzer targets, one per reader and one for the job parser (-DMESHPREP_FUZZ=ON with clang; see run.sh). The top-level
# CMakeLists adds -fsanitize=fuzzer-no-link,address,undefined to every compile; only these
# executables link the fuzzer runtime.
foreach(_fmt stl obj ply off gz)
  add_executable(fuzz_${_fmt} fuzz_reader.cpp)
  target_compile_definitions(fuzz_${_fmt} PRIVATE MESHPREP_FUZZ_FORMAT="${_fmt}")
  target_link_libraries(fuzz_${_fmt} PRIVATE meshprep_io meshprep_warnings)
  target_link_options(fuzz_${_fmt} PRIVATE -fsanitize=fuzzer)
endforeach()
add_custom_target(fuzz_readers DEPENDS fuzz_stl fuzz_obj fuzz_ply fuzz_off fuzz_gz)

# The job-spec parser (config/), seeded with the bundled example jobs.
add_executable(fuzz_job fuzz_job.cpp)
target_link_libraries(fuzz_job PRIVATE meshprep_config meshprep_warnings)
target_link_options(fuzz_job PRIVATE -fsanitize=fuzzer)

# The volume readers (NRRD, legacy VTK) and volume_dexels on what they read; the two pipeline
# files it needs are compiled in, so the sanitized build does not compile every stage.
add_executable(fuzz_nrrd fuzz_nrrd.cpp ${PROJECT_SOURCE_DIR}/pipeline/extract/volume.cpp ${PROJECT_SOURCE_DIR}/pipeline/extract/dexel.cpp)
target_link_libraries(fuzz_nrrd PRIVATE meshprep_io meshprep_warnings)
target_link_options(fuzz_nrrd PRIVATE -fsanitize=fuzzer)
