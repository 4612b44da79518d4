// Solid inputs of a job — a CSG tree (`input.csg`) or a sampled volume (`input.volume`), which
// the `isosurface` stage (pipeline/isosurface.h) turns into a mesh. Loading reads every file the
// solid names (CSG mesh primitives, the volume) and records them for the report and the job hash.
#pragma once

#include "config/job_spec.h"
#include "pipeline/core/context.h"
#include "pipeline/isosurface.h"

#include <nlohmann/json.hpp>

#include <memory>
#include <string>

namespace meshprep::service {

// The solid for the isosurface stage, with what the report and the job hash say of its files.
struct SolidInput : Solid {
  nlohmann::json info;                  // the report's "input"
  std::string sha256;                   // over the files read (empty when none)
};

bool has_solid_input(const config::JobSpec& spec);
// SHA-256 identifying the job's input files, as the job hash uses it: the mesh's or volume's
// bytes; for CSG the digests of its mesh primitives in order ("" when it names no file).
std::string input_sha256(const config::JobSpec& spec);
SolidInput load_solid(const config::JobSpec& spec, Context& ctx);

}  // namespace meshprep::service
