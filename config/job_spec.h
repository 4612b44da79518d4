// The typed job spec: what `meshprep run` executes. config/ turns JSON into this (with every
// problem reported by JSON Pointer); nothing downstream sees JSON.
#pragma once

#include "config/stages.h"
#include "config/validation.h"
#include "pipeline/quality.h"

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace meshprep {
struct CsgTree;  // pipeline/csg_tree.h
}

namespace meshprep::config {

inline constexpr int kJobVersion = 1;
inline constexpr std::size_t kMaxJobBytes = 1 << 20;  // a job spec larger than 1 MiB is refused
inline constexpr int kMaxJobDepth = 64;               // nesting deeper than this is refused

struct OutputSpec {
  std::filesystem::path mesh;                 // resolved, inside the output root; empty: a job that only measures
  std::filesystem::path report;               // JSON report (default: <mesh stem>.report.json beside the mesh)
  std::optional<std::filesystem::path> html;  // self-contained HTML report
  std::optional<std::filesystem::path> features;  // feature lines: .eMesh (OpenFOAM), .obj or .vtp polylines
  std::optional<std::filesystem::path> vtp;   // the output mesh with per-face quality arrays, for ParaView
  std::string format = "auto";                // auto (from the extension) | stl | stl_ascii | obj | ply | off

  // Every file the job writes, with its key under /output: mesh (when set), report, html, features, vtp.
  std::vector<std::pair<std::string, std::filesystem::path>> files() const;
};

// A quality gate: a report value compared with a limit. `pointer` is the JSON Pointer into the
// report; kind says how it is compared.
struct Gate {
  enum class Kind { Max, Min, True };
  std::string name;     // the job's key, e.g. "max_normal_deviation_p95_deg"
  std::string pointer;  // e.g. "/normal_deviation/p95_deg"
  Kind kind = Kind::Max;
  double limit = 0;     // for Max/Min
  bool required = true; // for True: the value must be true (a gate "closed": false is no gate)
};

// How a gate compares, as the report writes it: "<=", ">=" or "== true".
const char* gate_comparison(Gate::Kind kind);
// The gate's limit as the report writes it: the number, or true for a True gate.
nlohmann::json gate_limit(const Gate& gate);

// A sampled volume as input (`input.volume`): the solid is where the trilinear interpolant of the
// samples is above (or below) `iso`; an `isosurface` stage turns it into a mesh.
struct VolumeInputSpec {
  std::filesystem::path path;
  std::string format = "auto";             // auto (from the extension) | raw | nrrd | vtk
  std::array<int, 3> dims{0, 0, 0};        // raw only (required there): samples per axis
  std::array<double, 3> spacing{1, 1, 1};  // raw only: sample spacing (NRRD / VTK: from the header)
  std::array<double, 3> origin{0, 0, 0};   // raw only
  std::string type = "uint8";              // raw only: uint8 int8 uint16 int16 uint32 int32 float32 float64
  std::string endian = "little";           // raw only
  double iso = 0;                          // required
  bool inside_above = true;                // `inside`: "above" (default) or "below" the iso value
};

struct JobSpec {
  int version = kJobVersion;
  std::string name;
  std::filesystem::path job_file;     // absolute
  std::filesystem::path output_root;  // the job file's folder, or --output-dir
  std::filesystem::path input;        // resolved mesh path (empty for CSG and volume inputs)
  std::shared_ptr<const CsgTree> csg;           // `input.csg`: a solid described in the job
  std::optional<VolumeInputSpec> volume;        // `input.volume`: a sampled volume
  std::optional<std::filesystem::path> reference;
  std::vector<StageSpec> stages;
  QualityParams quality;              // the report's own parameters (`quality` key)
  OutputSpec output;
  std::vector<Gate> gates;
  std::string canonical_json;         // the spec as parsed, dumped canonically (for the job hash)
};

struct ParseOptions {
  std::optional<std::filesystem::path> output_dir;  // overrides the output root
};

// Thrown when a job spec is invalid; carries every diagnostic. Exit code 2.
class JobSpecError : public Error {
 public:
  JobSpecError(const std::string& file, Diagnostics diag)
      : Error(ExitCode::InvalidJob, file, "invalid job spec:\n" + diag.summary()), diag_(std::move(diag)) {}
  const Diagnostics& diagnostics() const { return diag_; }

 private:
  Diagnostics diag_;
};

// Parse and validate. `job_file` is used for error messages and to resolve relative paths.
JobSpec parse_job(std::string_view text, const std::filesystem::path& job_file, const ParseOptions& options = {});
// Read the file (size-capped) and parse it. Unreadable file: Error InvalidJob.
JobSpec load_job(const std::filesystem::path& job_file, const ParseOptions& options = {});

// The names of all gates a job may use, with the report value each reads.
const std::vector<Gate>& gate_catalogue();

// JSON Schema (draft 2020-12) of the job spec, generated from the same tables the parser uses.
nlohmann::json job_schema();

}  // namespace meshprep::config
