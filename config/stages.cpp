// Tables of every stage's parameters (and of the report's own), read from the job's JSON.
// Ranges here are the ones documented in the Params structs in pipeline/.
#include "config/stages.h"

#include "config/param_table.h"

#include <limits>

namespace meshprep::config {

using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

const ParamTable<CleanParams>& clean_table() {
  static const ParamTable<CleanParams> t = [] {
    ParamTable<CleanParams> p;
    p.number("weld_tolerance", &CleanParams::weld_tolerance, 0, kInf,
             "absolute weld distance in input units; 0 = use weld_tolerance_rel (default 0)")
        .number("weld_tolerance_rel", &CleanParams::weld_tolerance_rel, 0, 0.1,
                "weld distance as a fraction of the bounding-box diagonal, used when weld_tolerance is 0; "
                "0 welds only bit-identical points (default 1e-6)")
        .flag("remove_duplicate_faces", &CleanParams::remove_duplicate_faces,
              "remove faces repeating an earlier face's vertices, in either orientation (default true)")
        .flag("remove_degenerate_faces", &CleanParams::remove_degenerate_faces,
              "remove needles by collapses and caps by flips, Botsch & Kobbelt 2001b (default true)")
        .number("degenerate_angle_deg", &CleanParams::degenerate_angle_deg, 0, 30,
                "a face whose smallest angle is below this is degenerate, degrees (default 0.5)")
        .number("degenerate_max_change_rel", &CleanParams::degenerate_max_change_rel, 0, 1,
                "largest geometric change of a repair, fraction of the bbox diagonal (default 1e-3)")
        .integer("degenerate_max_passes", &CleanParams::degenerate_max_passes, 1, 1000,
                 "passes of the degenerate-face repair (default 10)")
        .flag("split_nonmanifold", &CleanParams::split_nonmanifold,
              "report non-manifold splits (they are always made when the mesh is built) (default true)")
        .flag("orient", &CleanParams::orient,
              "orient every component consistently, closed ones outward (default true)")
        .count("min_component_faces", &CleanParams::min_component_faces, 0, 1e12,
               "drop components with fewer faces (default 0: keep all)")
        .number("min_component_area_rel", &CleanParams::min_component_area_rel, 0, 1,
                "drop components below this fraction of the total area (default 0)")
        .flag("fill_holes", &CleanParams::fill_holes, "fill boundary loops up to max_hole_edges (default false)")
        .count("max_hole_edges", &CleanParams::max_hole_edges, 3, 1e9, "largest hole filled, in edges (default 100)");
    return p;
  }();
  return t;
}

const ParamTable<FeaturesParams>& features_table() {
  static const ParamTable<FeaturesParams> t = [] {
    using P = FeaturesParams;
    ParamTable<P> p;
    p.number("angle_deg", &P::angle_deg, 0, 180,
             "an interior edge is a feature when the angle between its face normals exceeds this, degrees "
             "(0 = flat; OpenFOAM's includedAngle is 180 minus this) (default 30)")
        .number("max_angle_deg", &P::max_angle_deg, 0, 180, "... and is at most this: the upper end of the band (default 180)")
        .number("corner_angle_deg", &P::corner_angle_deg, 0, 180,
                "a line vertex is a corner when the line turns by more than this, degrees (default 60)")
        .number("min_line_length", &P::min_line_length, 0, kInf, "drop dihedral feature lines shorter than this, input units (default 0)")
        .number("min_line_length_rel", &P::min_line_length_rel, 0, 1,
                "drop dihedral feature lines shorter than this fraction of the bbox diagonal (default 0)")
        .count("min_line_edges", &P::min_line_edges, 0, 1e9, "drop dihedral feature lines with fewer edges (default 0)")
        .flag("robust", &P::robust, "filter the face normals first (bilateral normal filtering) so scanner noise "
                                    "makes no spurious features; positions unchanged (default false)")
        .integer("robust_iterations", &P::robust_iterations, 1, 200, "bilateral filter iterations (default 10)")
        .number("robust_sigma_normal", &P::robust_sigma_normal, 0.01, 2, "range sigma of the filter, in |n_i - n_j| (default 0.4)")
        .number("robust_sigma_spatial_rel", &P::robust_sigma_spatial_rel, 0, 10,
                "spatial sigma, multiple of the mean centroid spacing (default 0.5)", true)
        .flag("curvature", &P::curvature, "compute principal curvatures and directions per vertex (default true)")
        .integer("curvature_rings", &P::curvature_rings, 1, 4, "curvature fit neighbourhood in edge rings, never across features (default 2)")
        .integer("curvature_histogram_bins", &P::curvature_histogram_bins, 1, 1000, "bins of the curvature histograms (default 20)");
    return p;
  }();
  return t;
}

const ParamTable<DecimateParams>& decimate_table() {
  static const ParamTable<DecimateParams> t = [] {
    using P = DecimateParams;
    ParamTable<P> p;
    p.count("target_faces", &P::target_faces, 0, 1e12, "stop at this many faces; 0 = use target_ratio (default 0)")
        .number("target_ratio", &P::target_ratio, 0, 1, "target as a fraction of the input faces (default 0.1)", true)
        .number("max_error", &P::max_error, 0, kInf,
                "enforced bound on the distance to the reference surface, input units; 0 = none (default 0)")
        .number("max_error_rel", &P::max_error_rel, 0, 1, "the same bound as a fraction of the bbox diagonal (default 0)")
        .number("max_normal_deviation_deg", &P::max_normal_deviation_deg, 0, 90,
                "refuse collapses that turn a face normal more than this, degrees; 0 = only flips (default 45)")
        .number("max_plane_distance_rel", &P::max_plane_distance_rel, 0, 1,
                "refuse collapses whose kept vertex is farther than this fraction of the bbox diagonal from the "
                "merged faces' planes (RMS); 0 = off (default 0.01)")
        .number("max_fold_angle_deg", &P::max_fold_angle_deg, 0, 180,
                "refuse collapses after which two neighbouring new faces meet at a dihedral angle above this, "
                "unless the fan had one as sharp before, degrees; 0 = off (default 150)")
        .number("min_triangle_quality", &P::min_triangle_quality, 0, 1,
                "refuse collapses making faces of quality 4*sqrt(3)*area/sum(l^2) below this (default 0: off)")
        .number("max_aspect_ratio", &P::max_aspect_ratio, 0, kInf, "refuse collapses making faces of aspect ratio above this (default 0: off)")
        .number("degenerate_angle_deg", &P::degenerate_angle_deg, 0, 30,
                "smallest angle a new face may have unless one as thin was beside it (CAD slivers), degrees "
                "(default 1)")
        .number("feature_angle_deg", &P::feature_angle_deg, 0, 180,
                "feature edges by dihedral angle when no features stage ran, degrees (default 30)")
        .number("corner_angle_deg", &P::corner_angle_deg, 0, 180, "corner angle when no features stage ran, degrees (default 50)")
        .flag("lock_features", &P::lock_features,
              "feature edges never collapse; otherwise they collapse only along their own line, whose ends may "
              "move in along it (default false)")
        .flag("check_self_intersections", &P::check_self_intersections,
              "refuse collapses whose new faces cross the surrounding 2-ring (default true)")
        .number("feature_plane_weight", &P::feature_plane_weight, 0, kInf, "weight of the constraint planes along features (default 1)")
        .integer("max_passes", &P::max_passes, 1, 100000, "upper bound on collapse passes (default 500)")
        .flag("write_feature_properties", &P::write_feature_properties,
              "keep the feature flags and vertex classes on the output for later stages (default true)");
    return p;
  }();
  return t;
}

const ParamTable<RemeshParams>& remesh_table() {
  static const ParamTable<RemeshParams> t = [] {
    using P = RemeshParams;
    ParamTable<P> p;
    p.number("target_edge_length", &P::target_edge_length, 0, kInf,
             "target edge length, input units; 0 = use target_edge_length_rel (default 0)")
        .number("target_edge_length_rel", &P::target_edge_length_rel, 0, 1,
                "target edge length as a fraction of the bbox diagonal (default 0.01)", true)
        .flag("adaptive", &P::adaptive,
              "curvature-adaptive sizes within [min, max] from approximation_error, graded (default false)")
        .number("min_edge_length", &P::min_edge_length, 0, kInf, "smallest adaptive edge length; 0 = min_edge_length_rel (default 0)")
        .number("min_edge_length_rel", &P::min_edge_length_rel, 0, 1, "the same as a fraction of the bbox diagonal (default 0.002)", true)
        .number("max_edge_length", &P::max_edge_length, 0, kInf,
                "largest adaptive edge length; 0 = max_edge_length_rel, else the target (default 0)")
        .number("max_edge_length_rel", &P::max_edge_length_rel, 0, 1, "the same as a fraction of the bbox diagonal (default 0)")
        .number("approximation_error", &P::approximation_error, 0, kInf,
                "chordal deviation bound of the adaptive sizes, input units; 0 = approximation_error_rel (default 0)")
        .number("approximation_error_rel", &P::approximation_error_rel, 0, 1,
                "the same as a fraction of the bbox diagonal (default 0.001)", true)
        .number("gradation", &P::gradation, 1, 10, "size gradation between neighbours, like MMG's hgrad (default 1.5)")
        .flag("feature_sizing", &P::feature_sizing,
              "cap the sizes on a feature line by its length and grade them into the surroundings, so short CAD lines and small holes are not spanned by slivers (default false)")
        .number("feature_gap_ratio", &P::feature_gap_ratio, 0, 0.5,
                "narrow strips between near-parallel feature lines: closer than this × the size, the weaker line is released and the strip folds onto the other; wider than that but under the size, sizes of 1.5 × the gap; corners and line ends closer than this × the size are merged; 0 = off (default 0.25)")
        .integer("iterations", &P::iterations, 1, 200, "split / collapse / flip / relax rounds (default 10)")
        .number("feature_angle_deg", &P::feature_angle_deg, 0, 180,
                "feature edges by dihedral angle when no features stage ran, degrees (default 30)")
        .number("corner_angle_deg", &P::corner_angle_deg, 0, 180, "corner angle when no features stage ran, degrees (default 60)")
        .flag("recover_features", &P::recover_features,
              "recover chamfered (aliased) sharp edges first: band vertices onto the tangent-plane intersection (default true)")
        .number("recovery_edge_angle_deg", &P::recovery_edge_angle_deg, 0, 180,
                "two normal clusters at least this far apart form a chamfered sharp edge, degrees (default 40)", true)
        .number("recovery_cluster_angle_deg", &P::recovery_cluster_angle_deg, 0, 45,
                "normal spread of one plane of a chamfered edge, degrees (default 8)", true)
        .number("recovery_max_move", &P::recovery_max_move, 0, 10,
                "largest recovery move, in local mean edge lengths (default 0.75)", true)
        .flag("project", &P::project, "project the vertices back to the reference surface (default true)")
        .number("relaxation", &P::relaxation, 0, 1, "tangential relaxation step, 1 = to the area-weighted centroid (default 1)", true)
        .number("polish_angle_deg", &P::polish_angle_deg, 0, 60,
                "after the rounds, flip edges and move smooth vertices of faces under this angle that touch no corner, when that raises the smallest angle; 0 = off (default 30)");
    return p;
  }();
  return t;
}

// The rows every grid extraction shares (ExtractionParams), for the isosurface and wrap tables.
template <class P>
void extraction_rows(ParamTable<P>& p, double min_resolution, const std::string& resolution_doc) {
  p.integer("resolution", &P::resolution, min_resolution, 2048,
            "cells along the longest side of the padded bounding box; " + resolution_doc + "; more than 2048 is refused")
      .number("voxel_size", &P::voxel_size, 0, kInf, "cell size in input units, instead of resolution (default 0)")
      .integer("padding_cells", &P::padding_cells, 1, 16, "empty cells around the bounding box (default 2)")
      .number("feature_angle_deg", &P::feature_angle_deg, 0, 180,
              "a cell whose surface normals span a cone wider than this gets a feature point (Extended Marching "
              "Cubes); 180 = plain Marching Cubes, degrees (default 30)", true)
      .number("corner_angle_deg", &P::corner_angle_deg, 0, 90, "a feature point is a corner beyond this, degrees (default 30)", true)
      .number("singular_value_threshold", &P::singular_value_threshold, 0, 0.99,
              "relative singular values dropped in the feature-point solve (default 0.1)")
      .flag("flip_features", &P::flip_features, "flip edges so neighbouring feature points connect (default true)")
      .count("max_faces", &P::max_faces, 1, 1e10, "cap on the output faces (default 50000000)");
}

const ParamTable<IsosurfaceStageParams>& isosurface_table() {
  static const ParamTable<IsosurfaceStageParams> t = [] {
    ParamTable<IsosurfaceStageParams> p;
    extraction_rows(p, 0, "0 = 64 for CSG, the volume's own spacing for a volume (default 0)");
    return p;
  }();
  return t;
}

const ParamTable<WrapParams>& wrap_table() {
  static const ParamTable<WrapParams> t = [] {
    ParamTable<WrapParams> p;
    extraction_rows(p, 4, "default 128");
    p.flag("keep_regions", &WrapParams::keep_regions,
           "output faces keep the region of the input face they came from (default true)");
    return p;
  }();
  return t;
}

const ParamTable<QualityParams>& quality_table() {
  static const ParamTable<QualityParams> t = [] {
    ParamTable<QualityParams> p;
    p.number("feature_angle_deg", &QualityParams::feature_angle_deg, 0, 180,
             "edges whose normal jump exceeds this are feature edges in the report, unless a features "
             "stage marked them; OpenFOAM's includedAngle is 180 minus this (default 30)")
        .number("flat_angle_deg", &QualityParams::flat_angle_deg, 0, 180,
                "reference faces whose edges all bend less than this count as flat, else blend (default 1)")
        .integer("samples_per_face", &QualityParams::samples_per_face, 1, 64,
                 "sample points per face for normal deviation and distance (default 7)")
        .flag("self_intersections", &QualityParams::self_intersections,
              "check face pairs for self-intersections (default true)")
        .number("histogram_bin_deg", &QualityParams::histogram_bin_deg, 0.01, 45,
                "bin width of the angle histograms, degrees (default 1)", true);
    return p;
  }();
  return t;
}

struct StageType {
  StageInfo info;
  // Reads the parameters into a StageParams holding this type's Params.
  void (*read)(const json&, const std::string&, StageParams&, Diagnostics&);
  json (*schema)();
};

template <class P>
void read_with(const ParamTable<P>& table, const json& obj, const std::string& at, StageParams& out, Diagnostics& diag) {
  P params{};
  table.read(obj, at, params, diag, {"type"});
  out = params;
}

const std::vector<StageType>& stage_types() {
  static const std::vector<StageType> types = {
      {{"clean",
        "weld, remove duplicate and degenerate faces, split non-manifold edges and vertices, orient, drop small "
        "components, optionally fill holes"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(clean_table(), o, at, out, d); },
       [] { return clean_table().schema_properties(); }},
      {{"features",
        "feature edges by dihedral-angle band plus boundaries and region borders, corners, chained feature lines "
        "with ids, short-line trimming, robust mode for noisy scans, principal curvatures and directions"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(features_table(), o, at, out, d); },
       [] { return features_table().schema_properties(); }},
      {{"decimate",
        "quadric edge collapse (Garland & Heckbert 1997) in ranked passes over independent sets; features locked or "
        "collapsed only along their line, corners fixed; distance, normal and quality bounds enforced; never flips"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(decimate_table(), o, at, out, d); },
       [] { return decimate_table().schema_properties(); }},
      {{"remesh",
        "feature-sensitive isotropic or curvature-adaptive remeshing (Botsch & Kobbelt 2004): split, collapse, "
        "flip to valence 6, tangential relaxation, projection; features slide along their lines, corners fixed; "
        "chamfered sharp edges recovered"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(remesh_table(), o, at, out, d); },
       [] { return remesh_table().schema_properties(); }},
      {{"isosurface",
        "a CSG or volume input into a closed, manifold mesh by Extended Marching Cubes (Kobbelt et al. 2001) on exact "
        "Hermite data: feature points on sharp edges and corners; must be the first stage"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(isosurface_table(), o, at, out, d); },
       [] { return isosurface_table().schema_properties(); }},
      {{"wrap",
        "the current mesh, however dirty (holes, self-intersections, overlaps), into one closed, manifold surface "
        "that keeps sharp edges: tri-dexels by triangle projection with a three-axis inside vote, then Extended "
        "Marching Cubes"},
       [](const json& o, const std::string& at, StageParams& out, Diagnostics& d) { read_with(wrap_table(), o, at, out, d); },
       [] { return wrap_table().schema_properties(); }},
  };
  return types;
}

}  // namespace

const std::vector<StageInfo>& stage_catalogue() {
  static const std::vector<StageInfo> infos = [] {
    std::vector<StageInfo> v;
    for (const auto& t : stage_types()) v.push_back(t.info);
    return v;
  }();
  return infos;
}

bool parse_stage(const json& obj, const std::string& pointer, StageSpec& out, Diagnostics& diag) {
  if (!obj.is_object()) {
    diag.error(pointer, "a stage must be an object {\"type\": ...}, not " + type_name(obj));
    return false;
  }
  const auto type = obj.find("type");
  if (type == obj.end()) {
    diag.error(pointer, "missing required key 'type'");
    return false;
  }
  if (!type->is_string()) {
    diag.error(pointer + "/type", "must be a string, not " + type_name(*type));
    return false;
  }
  std::vector<std::string> names;
  for (const auto& t : stage_types()) {
    names.push_back(t.info.type);
    if (t.info.type != type->get<std::string>()) continue;
    out.type = t.info.type;
    out.pointer = pointer;
    const std::size_t before = diag.items().size();
    t.read(obj, pointer, out.params, diag);
    return diag.items().size() == before;
  }
  diag.unknown_value(pointer + "/type", type->get<std::string>(), names);
  return false;
}

json stage_schemas() {
  json one_of = json::array();
  for (const auto& t : stage_types()) {
    json props = t.schema();
    props["type"] = {{"const", t.info.type}};
    one_of.push_back({{"type", "object"},
                      {"description", t.info.doc},
                      {"properties", props},
                      {"required", {"type"}},
                      {"additionalProperties", false}});
  }
  return {{"oneOf", one_of}};
}

void parse_quality(const json& obj, const std::string& pointer, QualityParams& out, Diagnostics& diag) {
  quality_table().read(obj, pointer, out, diag);
}

json quality_schema() {
  return {{"type", "object"},
          {"description", "parameters of the quality report"},
          {"properties", quality_table().schema_properties()},
          {"additionalProperties", false}};
}

}  // namespace meshprep::config
