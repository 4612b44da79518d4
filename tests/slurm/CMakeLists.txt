# The Slurm array integration test (tests/slurm/run_array_test.sh): a one-node Slurm cluster on
# localhost runs deploy/slurm-array.sh. Skipped (exit 77) unless MESHPREP_SLURM_TEST=1 in the
# environment of ctest; needs root. About 15 s once slurm-wlm and munge are installed.
add_test(NAME slurm_array_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_array_test.sh $<TARGET_FILE:meshprep>)
set_tests_properties(slurm_array_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1200 LABELS "slurm;integration")
