// The meshprep command line: subcommands as a table (run, validate, report, schema), options
// parsed apart from execution. Machine output (JSON) goes to stdout, logs to stderr.
#pragma once

namespace meshprep::service {

// Returns the process exit code (DESIGN.md: 0 ok, 1 gates failed, 2 usage/job spec,
// 3 input data, 4 processing, 5 resource limit).
int run_cli(int argc, char** argv);

}  // namespace meshprep::service
