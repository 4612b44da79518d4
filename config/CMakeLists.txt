# config/ reads only the Params structs of pipeline/ and their tables (meshprep_params), so the
# job parser (and its fuzzer) builds without the stages.
meshprep_library(meshprep_config ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC_LINKS meshprep_params nlohmann_json::nlohmann_json)
