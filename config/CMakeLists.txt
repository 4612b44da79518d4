meshprep_library(meshprep_config ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC_LINKS meshprep_pipeline nlohmann_json::nlohmann_json)
