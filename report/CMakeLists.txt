# report/: the report as JSON (the quality report, the exact deviation, the job's own sections),
# its self-contained HTML page and its JSON Schema; linked by service/ (run, report, batch, serve).
meshprep_library(meshprep_report ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC_LINKS meshprep_pipeline nlohmann_json::nlohmann_json)

# The report's JSON Schema ships in config/ for editors and is compiled in for `meshprep schema report`.
set(_schema ${PROJECT_SOURCE_DIR}/config/report.schema.json)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_schema})
if(EXISTS ${_schema})
  file(READ ${_schema} MESHPREP_REPORT_SCHEMA_TEXT)
else()
  set(MESHPREP_REPORT_SCHEMA_TEXT "{}")
endif()
configure_file(report_schema_data.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/report/report_schema_data.h @ONLY)
target_include_directories(meshprep_report PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
