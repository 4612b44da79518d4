// meshprep command-line entry point: all logic lives in service/cli.cpp so tests can drive it.
#include "service/cli.h"

int main(int argc, char** argv) { return meshprep::service::run_cli(argc, argv); }
