find_package(CLI11 REQUIRED)
# The CLI and the job runner here, `meshprep batch` in batch/, `meshprep serve` and `submit` in serve/.
meshprep_library(meshprep_service ${CMAKE_CURRENT_SOURCE_DIR} RECURSE EXCLUDE "/service/main\\.cpp$"
  PUBLIC_LINKS meshprep_config meshprep_io meshprep_pipeline meshprep_report nlohmann_json::nlohmann_json CLI11::CLI11)

# serve/submit: cpp-httplib (Debian builds it as a shared library; pkg-config carries the
# OPENSSL/ZLIB/BROTLI defines its ABI needs) and SQLite for the durable job queue.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(SQLite3 REQUIRED)
target_link_libraries(meshprep_service PUBLIC PkgConfig::HTTPLIB PRIVATE SQLite::SQLite3)

add_executable(meshprep main.cpp)
target_link_libraries(meshprep PRIVATE meshprep_service meshprep_warnings)
