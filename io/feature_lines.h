// Feature line writers: OpenFOAM edgeMesh (.eMesh, FoamFile class featureEdgeMesh: a points
// list and an edges list; snappyHexMesh snaps to it through `features ( { file "x.eMesh";
// level N; } );`), OBJ polylines (`v` + `l`, one `g line_<id>` group per line) and VTK XML
// PolyData polylines for ParaView (.vtp, cell data line_id and closed). Points
// shared by several lines (corners) are written once, so the edge graph stays connected.
// All write atomically (io::AtomicFile) with full double precision.
#pragma once

#include "io/vtp.h"
#include "pipeline/features.h"

#include <filesystem>
#include <string>
#include <vector>

namespace meshprep::io {

// Throw Error(Processing) when the file cannot be written or a point is not finite.
void write_feature_lines_emesh(const std::vector<FeatureLine>& lines, const std::filesystem::path& path);
void write_feature_lines_obj(const std::vector<FeatureLine>& lines, const std::filesystem::path& path);

// The .vtp content: one polyline cell per line (a closed line repeats its first point).
VtpPolyData feature_lines_vtp(const std::vector<FeatureLine>& lines);

// By extension (.eMesh, .obj or .vtp, case-insensitive); Error(InvalidJob) for any other.
void write_feature_lines(const std::vector<FeatureLine>& lines, const std::filesystem::path& path);

// True for .eMesh, .obj and .vtp (case-insensitive).
bool is_supported_feature_lines_path(const std::filesystem::path& path);

// The file contents, as written by the functions above (for tests and in-memory use).
std::string feature_lines_emesh_text(const std::vector<FeatureLine>& lines, const std::string& object_name);
std::string feature_lines_obj_text(const std::vector<FeatureLine>& lines);

}  // namespace meshprep::io
