# config/ reads only the Params structs of pipeline/ (headers), so it links the core alone: the
# job parser (and its fuzzer) builds without the stages.
meshprep_library(meshprep_config ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC_LINKS meshprep_core nlohmann_json::nlohmann_json)
