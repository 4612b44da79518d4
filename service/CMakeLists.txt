meshprep_library(meshprep_service ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE ".*/main\\.cpp$"
  PUBLIC_LINKS meshprep_config meshprep_io meshprep_pipeline nlohmann_json::nlohmann_json CLI11::CLI11)
add_executable(meshprep main.cpp)
target_link_libraries(meshprep PRIVATE meshprep_service meshprep_warnings)
