// Embree 3 wrapper for the reference surface. The BVH is built over float vertices (Embree's
// only format), but every distance and closest point is computed in double from the positions
// kept here: the rtcPointQuery callback runs Ericson's exact point-triangle test and shrinks the
// query radius (the pattern of Embree's closest_point tutorial); the radius carries a small margin
// for the float rounding of the BVH boxes. Rays use rtcIntersect1 on a robust scene; the hit
// distance is then re-evaluated in double on the hit triangle's plane.
#include "pipeline/core/reference_surface.h"

#include "pipeline/core/context.h"
#include "pipeline/core/error.h"
#include "pipeline/core/geometry.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <limits>
#include <string>

namespace meshprep {

namespace {

constexpr const char* kWhere = "reference surface";

const char* embree_error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "none";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unknown error";
}

void check_device(RTCDevice device, const char* step) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE)
    throw Error(ExitCode::Processing, kWhere, std::string("Embree failed in ") + step + ": " + embree_error_name(e));
}

// Per-query state handed to the Embree callback through userPtr.
struct QueryState {
  const ReferenceSurface* surface;
  Vec3 p;
  double limit;       // candidates farther than this are ignored (inf = unbounded)
  double tie;         // equal-distance window (only used with a preferred normal)
  double margin;      // float rounding margin added to the Embree radius
  const Vec3* preferred;
  double min_dot;     // faces facing away from *preferred by more than this are skipped
  double best_d = std::numeric_limits<double>::infinity();
  Vec3 best_point{0, 0, 0};
  std::uint32_t best_face = ~0u;
};

Vec3 corner(const ReferenceSurface& s, std::uint32_t f, int k) { return s.vertex(s.triangles()[3 * f + k]); }

// Offers face f to the query; returns true if it became the answer.
bool offer(QueryState& st, std::uint32_t f) {
  const ReferenceSurface& s = *st.surface;
  if (st.min_dot >= -1 && OpenMesh::dot(s.face_normal(f), *st.preferred) < st.min_dot) return false;
  // The distance to the face's plane is a lower bound of the distance to the face: most
  // candidates Embree hands over are rejected here without the region test.
  const double plane = std::abs(OpenMesh::dot(s.face_normal(f), st.p - corner(s, f, 0)));
  if (plane > st.limit || (st.best_face != ~0u && plane > st.best_d + st.tie)) return false;
  const Vec3 q = geom::closest_point_on_triangle(st.p, corner(s, f, 0), corner(s, f, 1), corner(s, f, 2));
  const double d = (st.p - q).norm();
  if (!(d <= st.limit)) return false;
  bool take = st.best_face == ~0u || d < st.best_d;
  if (st.preferred && st.best_face != ~0u) {
    if (d < st.best_d - st.tie) {
      take = true;
    } else if (d <= st.best_d + st.tie) {
      take = OpenMesh::dot(s.face_normal(f), *st.preferred) > OpenMesh::dot(s.face_normal(st.best_face), *st.preferred);
    } else {
      take = false;
    }
  }
  if (!take) return false;
  st.best_d = d;
  st.best_point = q;
  st.best_face = f;
  return true;
}

float search_radius(const QueryState& st) {
  const double r = st.best_d + st.tie + st.margin;
  return std::nextafter(static_cast<float>(r), std::numeric_limits<float>::infinity());
}

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
  auto& st = *static_cast<QueryState*>(args->userPtr);
  if (!offer(st, args->primID)) return false;
  const float r = search_radius(st);
  if (r < args->query->radius) {
    args->query->radius = r;
    return true;
  }
  return false;
}

}  // namespace

struct ReferenceSurface::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

ReferenceSurface::ReferenceSurface(const Mesh& mesh) {
  std::vector<std::uint32_t> remap(mesh.n_vertices(), ~0u);
  for (auto v : mesh.vertices()) {  // skips deleted vertices
    remap[v.idx()] = static_cast<std::uint32_t>(positions_.size() / 3);
    const Vec3& p = mesh.point(v);
    positions_.insert(positions_.end(), {p[0], p[1], p[2]});
  }
  triangles_.reserve(3 * mesh.n_faces());
  for (auto f : mesh.faces()) {
    for (auto v : f.vertices()) triangles_.push_back(remap[v.idx()]);
  }
  build();
}

ReferenceSurface::ReferenceSurface(std::vector<double> positions, std::vector<std::uint32_t> triangles)
    : positions_(std::move(positions)), triangles_(std::move(triangles)) {
  build();
}

ReferenceSurface::~ReferenceSurface() = default;

void ReferenceSurface::build() {
  if (positions_.size() % 3 != 0 || triangles_.size() % 3 != 0)
    throw Error(ExitCode::InvalidInput, kWhere, "position or index array length is not a multiple of 3");
  const std::size_t nv = positions_.size() / 3, nf = triangles_.size() / 3;
  if (nv > std::numeric_limits<std::uint32_t>::max() - 1 || nf > std::numeric_limits<std::uint32_t>::max() - 1)
    throw Error(ExitCode::ResourceLimit, kWhere, "more than 2^32-2 vertices or faces");
  double max_abs = 0;
  Vec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (std::size_t i = 0; i < nv; ++i) {
    const Vec3 p = vertex(static_cast<std::uint32_t>(i));
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p[k]) || std::abs(p[k]) > 1e30)
        throw Error(ExitCode::InvalidInput, kWhere, "vertex " + std::to_string(i) + " has a non-finite or huge coordinate");
      max_abs = std::max(max_abs, std::abs(p[k]));
    }
    lo.minimize(p);
    hi.maximize(p);
  }
  for (std::size_t i = 0; i < triangles_.size(); ++i)
    if (triangles_[i] >= nv)
      throw Error(ExitCode::InvalidInput, kWhere, "face " + std::to_string(i / 3) + " has vertex index " +
                                                      std::to_string(triangles_[i]) + " out of range");
  bbox_diagonal_ = nv ? (hi - lo).norm() : 0.0;
  tie_tolerance_ = 1e-9 * bbox_diagonal_;
  // Float rounding moves each BVH box by at most ~2^-24 relative to the coordinate magnitude.
  float_margin_ = 4.0 * std::numeric_limits<float>::epsilon() * max_abs;

  face_normals_.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto fi = static_cast<std::uint32_t>(f);
    face_normals_[f] = geom::triangle_normal(corner(*this, fi, 0), corner(*this, fi, 1), corner(*this, fi, 2));
  }

}

// The BVH is built on the first query that needs it (std::call_once: thread-safe, and retried if
// it threw): a stage that answers most queries by a local walk (remesh) may never need it.
RTCSceneTy* ReferenceSurface::scene() const {
  std::call_once(embree_once_, [this] { build_bvh(); });
  return embree_->scene;
}

void ReferenceSurface::build_bvh() const {
  const std::size_t nv = positions_.size() / 3, nf = triangles_.size() / 3;
  auto embree = std::make_unique<Embree>();
  embree->device = rtcNewDevice(nullptr);
  if (!embree->device)
    throw Error(ExitCode::Processing, kWhere, std::string("Embree device creation failed: ") +
                                                  embree_error_name(rtcGetDeviceError(nullptr)));
  embree->scene = rtcNewScene(embree->device);
  check_device(embree->device, "rtcNewScene");
  rtcSetSceneFlags(embree->scene, RTC_SCENE_FLAG_ROBUST);
  if (nf > 0) {
    RTCGeometry geometry = rtcNewGeometry(embree->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    check_device(embree->device, "rtcNewGeometry");
    auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                           3 * sizeof(float), nv));
    auto* ib = static_cast<std::uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                                   RTC_FORMAT_UINT3, 3 * sizeof(std::uint32_t), nf));
    if (!vb || !ib) {
      rtcReleaseGeometry(geometry);
      check_device(embree->device, "rtcSetNewGeometryBuffer");
      throw Error(ExitCode::ResourceLimit, kWhere, "Embree could not allocate the geometry buffers");
    }
    for (std::size_t i = 0; i < positions_.size(); ++i) vb[i] = static_cast<float>(positions_[i]);
    std::copy(triangles_.begin(), triangles_.end(), ib);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(embree->scene, geometry);
    rtcReleaseGeometry(geometry);
    check_device(embree->device, "geometry commit");
  }
  rtcCommitScene(embree->scene);
  check_device(embree->device, "rtcCommitScene");
  embree_ = std::move(embree);
}

ClosestPoint ReferenceSurface::closest_point(const Vec3& p, double max_distance) const {
  QueryOptions options;
  options.max_distance = max_distance;
  return closest_point(p, options);
}

ClosestPoint ReferenceSurface::closest_point(const Vec3& p, const QueryOptions& options) const {
  ClosestPoint out;
  if (face_count() == 0) return out;
  QueryState st{this, p,
                options.max_distance < 0 ? std::numeric_limits<double>::infinity() : options.max_distance,
                options.preferred_normal ? tie_tolerance_ : 0.0, float_margin_, options.preferred_normal,
                options.preferred_normal ? options.min_normal_dot : -2.0};
  if (options.hint_face < face_count()) offer(st, options.hint_face);

  RTCPointQuery query;
  query.x = static_cast<float>(p[0]);
  query.y = static_cast<float>(p[1]);
  query.z = static_cast<float>(p[2]);
  query.time = 0.f;
  if (st.best_face != ~0u) {
    query.radius = search_radius(st);
  } else if (std::isinf(st.limit)) {
    query.radius = std::numeric_limits<float>::infinity();
  } else {
    query.radius = std::nextafter(static_cast<float>(st.limit + float_margin_), std::numeric_limits<float>::infinity());
  }
  // Embree compares the query point in float; pad the radius by the query point's own rounding.
  const double p_round = (Vec3(query.x, query.y, query.z) - p).norm();
  query.radius = std::nextafter(query.radius + static_cast<float>(p_round), std::numeric_limits<float>::infinity());
  st.margin += p_round;

  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  rtcPointQuery(scene(), &query, &context, point_query_callback, &st);
  if (st.best_face == ~0u) return out;
  out.found = true;
  out.point = st.best_point;
  out.distance = st.best_d;
  out.face = st.best_face;
  out.normal = face_normals_[st.best_face];
  return out;
}

RayHit ReferenceSurface::intersect(const Vec3& origin, const Vec3& dir, double t_min, double t_max) const {
  RayHit out;
  if (face_count() == 0 || !(dir.sqrnorm() > 0)) return out;
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin[0]);
  rh.ray.org_y = static_cast<float>(origin[1]);
  rh.ray.org_z = static_cast<float>(origin[2]);
  rh.ray.dir_x = static_cast<float>(dir[0]);
  rh.ray.dir_y = static_cast<float>(dir[1]);
  rh.ray.dir_z = static_cast<float>(dir[2]);
  rh.ray.tnear = static_cast<float>(std::max(0.0, t_min));
  rh.ray.tfar = t_max < 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(t_max);
  rh.ray.time = 0.f;
  rh.ray.mask = ~0u;
  rh.ray.id = 0;
  rh.ray.flags = 0;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  rtcIntersect1(scene(), &context, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  out.hit = true;
  out.face = rh.hit.primID;
  out.normal = face_normals_[out.face];
  out.t = rh.ray.tfar;
  // Re-evaluate t in double on the hit plane; keep Embree's float t for grazing rays.
  const double denom = OpenMesh::dot(out.normal, dir);
  if (std::abs(denom) > 1e-6 * dir.norm()) {
    const double t = OpenMesh::dot(out.normal, corner(*this, out.face, 0) - origin) / denom;
    if (std::isfinite(t) && std::abs(t - out.t) <= 1e-4 * (1 + std::abs(out.t))) out.t = t;
  }
  return out;
}

std::shared_ptr<const ReferenceSurface> target_surface(const Mesh& mesh) {
  OpenMesh::MPropHandleT<std::shared_ptr<const ReferenceSurface>> h;
  return mesh.get_property_handle(h, kTargetSurface) ? mesh.property(h) : nullptr;
}

std::shared_ptr<const ReferenceSurface> surface_to_follow(const Mesh& mesh, const Context& ctx, bool job_reference) {
  std::shared_ptr<const ReferenceSurface> target = target_surface(mesh);
  return target ? target : job_reference ? ctx.reference_ptr() : nullptr;
}

void set_target_surface(Mesh& mesh, std::shared_ptr<const ReferenceSurface> surface) {
  OpenMesh::MPropHandleT<std::shared_ptr<const ReferenceSurface>> h;
  if (!mesh.get_property_handle(h, kTargetSurface)) mesh.add_property(h, kTargetSurface);
  mesh.property(h) = std::move(surface);
}

}  // namespace meshprep
