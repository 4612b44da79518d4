// Errors inside the library are exceptions of one type; the job boundary (service/) turns them
// into a structured job error and one of the documented exit codes. Nothing else escapes a job.
#pragma once

#include "pipeline/core/text.h"

#include <stdexcept>
#include <string>

namespace meshprep {

// Values are the CLI exit codes of the contract (DESIGN.md).
enum class ExitCode : int {
  Ok = 0,
  GatesFailed = 1,
  InvalidJob = 2,      // usage or invalid job spec
  InvalidInput = 3,    // unreadable or invalid input data
  Processing = 4,      // processing failure
  ResourceLimit = 5,   // resource limit exceeded (size caps, memory, time)
};

class Error : public std::runtime_error {
 public:
  // `where` is a place a user can find: "file.stl: byte 84", "file.obj: line 12",
  // "job.json: /stages/2/target_edge_length". Both are kept as valid UTF-8 (other bytes, of a
  // file name or quoted content, as \xNN), so every error can go into JSON.
  Error(ExitCode code, const std::string& where, const std::string& reason)
      : Error(code, escape_invalid_utf8(where), escape_invalid_utf8(reason), 0) {}
  ExitCode code() const { return code_; }
  const std::string& where() const { return where_; }
  const std::string& reason() const { return reason_; }

 private:
  Error(ExitCode code, std::string where, std::string reason, int /*sanitised*/)
      : std::runtime_error(where.empty() ? reason : where + ": " + reason),
        code_(code), where_(std::move(where)), reason_(std::move(reason)) {}
  ExitCode code_;
  std::string where_;
  std::string reason_;
};

// Thrown when Context::check_cancel() sees a cancellation request.
class Cancelled : public Error {
 public:
  Cancelled() : Error(ExitCode::Processing, "", "cancelled") {}
};

}  // namespace meshprep
