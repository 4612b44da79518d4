find_package(CLI11 REQUIRED)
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

# serve/submit: cpp-httplib (Debian builds it as a shared library; pkg-config carries the
# OPENSSL/ZLIB/BROTLI defines its ABI needs) and SQLite for the durable job queue.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(SQLite3 REQUIRED)
target_link_libraries(meshprep_service PUBLIC PkgConfig::HTTPLIB PRIVATE SQLite::SQLite3)

add_executable(meshprep main.cpp)
target_link_libraries(meshprep PRIVATE meshprep_service meshprep_warnings)
