// The 3D view of the HTML report: a display copy of the output mesh, coloured by normal deviation,
// minimum angle or region (a switch), with the worst faces marked and listed where they are;
// orbit and zoom. three.js (Debian's libjs-three) is inlined when the page is written, so the
// page stays one self-contained file. A big mesh is shown through a vertex-clustered copy of at
// most `max_faces` faces (each shown face carries the worst value of the faces merged into it),
// and the page says so; the marked worst faces are always the output's own.
#pragma once

#include "pipeline/core/mesh.h"
#include "pipeline/quality.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace meshprep::report {

struct ReportView {
  std::vector<float> positions;             // x y z per display vertex
  std::vector<std::uint32_t> triangles;     // 3 display vertices per display face
  std::vector<float> normal_deviation_deg;  // per display face; empty without a reference
  std::vector<float> min_angle_deg;         // per display face
  std::vector<std::uint16_t> region;        // per display face
  std::vector<std::string> region_names;
  std::size_t faces = 0;    // faces of the output mesh
  double cell = 0;          // 0: the display copy is the mesh; else the clustering grid's cell size
  struct Face {
    std::uint32_t face;                     // index among the output's faces
    float value;
    std::array<float, 9> corners;
  };
  std::vector<Face> worst_deviation, worst_angle;  // worst first
};

inline constexpr std::size_t kMaxViewFaces = 200000;  // about 10 MB of page data
inline constexpr std::size_t kWorstFaces = 20;

ReportView make_report_view(const Mesh& mesh, const QualityFaceFields& fields, std::size_t max_faces = kMaxViewFaces);

// The view's HTML (canvas, controls, the data as base64 and the script). `three_js` and
// `orbit_controls_js` are the library texts (the page has no view without them: see
// load_three_js).
std::string report_view_html(const ReportView& view, const std::string& three_js, const std::string& orbit_controls_js);

// The page's 3D section for `mesh`: the view, or (three.js absent) a sentence saying why there is
// none, with `why` set for the caller's log.
std::string view_section_html(const Mesh& mesh, const QualityFaceFields& fields, std::string& why);

// three.min.js and OrbitControls.js from libjs-three (or $MESHPREP_THREE_JS_DIR, holding
// build/three.min.js and examples/js/controls/OrbitControls.js); false when absent, with `why`.
bool load_three_js(std::string& three_js, std::string& orbit_controls_js, std::string& why);

}  // namespace meshprep::report
