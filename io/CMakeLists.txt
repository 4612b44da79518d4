meshprep_library(meshprep_io ${CMAKE_CURRENT_SOURCE_DIR} PUBLIC_LINKS meshprep_core ZLIB::ZLIB)
