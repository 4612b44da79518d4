meshprep_library(meshprep_service ${CMAKE_CURRENT_SOURCE_DIR} EXCLUDE ".*/main\\.cpp$"
  PUBLIC_LINKS meshprep_config meshprep_io meshprep_pipeline nlohmann_json::nlohmann_json CLI11::CLI11)

# The report's JSON Schema ships in config/ for editors and is compiled in for `meshprep schema report`.
set(_schema ${PROJECT_SOURCE_DIR}/config/report.schema.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_schema})
if(EXISTS ${_schema})
  file(READ ${_schema} MESHPREP_REPORT_SCHEMA_TEXT)
else()
  set(MESHPREP_REPORT_SCHEMA_TEXT "{}")
endif()
configure_file(report_schema_data.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/service/report_schema_data.h @ONLY)
target_include_directories(meshprep_service PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(meshprep main.cpp)
target_link_libraries(meshprep PRIVATE meshprep_service meshprep_warnings)
