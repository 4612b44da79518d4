// Reading `input.csg` of a job: the JSON form of pipeline/csg_tree.h. A node is an object with
// exactly one key naming its kind:
//   {"sphere": {"center": [x,y,z], "radius": r}}
//   {"box": {"min": [x,y,z], "max": [x,y,z]}}
//   {"cylinder": {"a": [..], "b": [..], "radius": r}}            capped, around segment a-b
//   {"capsule": {"a": [..], "b": [..], "radius": r}}
//   {"torus": {"center": [..], "axis": [..] (default [0,0,1]), "major_radius": R, "minor_radius": r}}
//   {"mesh": {"path": "part.stl"}}                               closed mesh, loaded by the runner
//   {"milling": {"tool": {"type": "ball"|"flat", "radius": r, "length": L}, "path": [[x,y,z], ...]}}
//   {"union": [node, ...]}  {"intersection": [node, ...]}  {"difference": [first, minus, ...]}
//   {"transform": {"translate": [..], "rotate_deg": [rx,ry,rz], "scale": s | [sx,sy,sz], "child": node}}
// Every problem is collected in `diag` with its JSON Pointer; the returned tree is meaningful
// only when diag.ok(). Limits: nesting depth kMaxCsgDepth, kMaxCsgNodes nodes, kMaxCsgPathPoints
// milling path points in total.
#pragma once

#include "config/validation.h"
#include "pipeline/csg_tree.h"

#include <nlohmann/json.hpp>

#include <string>

namespace meshprep::config {

inline constexpr int kMaxCsgDepth = 64;
inline constexpr std::size_t kMaxCsgNodes = 100000;
// Each milling segment compiles to one or two primitives (~1 KB): a million points ~ 1-2 GB.
inline constexpr std::size_t kMaxCsgPathPoints = 1000000;

// `pointer` is the JSON Pointer of `node` in the job ("/input/csg").
CsgTree parse_csg(const nlohmann::json& node, const std::string& pointer, Diagnostics& diag);

}  // namespace meshprep::config
