// meshprep command-line entry point: all logic lives in service/cli.cpp so tests can drive it.
#include "service/cli.h"
#include "service/malloc_setup.h"

int main(int argc, char** argv) {
  meshprep::service::reexec_with_huge_page_malloc(argv);
  return meshprep::service::run_cli(argc, argv);
}
