#include "config/csg_parse.h"

#include <algorithm>
#include <cmath>
#include <optional>

namespace meshprep::config {

using nlohmann::json;

namespace {

const std::vector<std::string>& node_kinds() {
  static const std::vector<std::string> k = {"sphere", "box",   "cylinder", "capsule",      "torus",      "mesh",
                                             "milling", "union", "intersection", "difference", "transform"};
  return k;
}

class CsgParser {
 public:
  explicit CsgParser(Diagnostics& diag) : diag_(diag) {}

  csg::Node node(const json& j, const std::string& at, int depth) {
    csg::Node out;
    if (depth > kMaxCsgDepth) {
      diag_.error(at, "CSG nesting is deeper than " + std::to_string(kMaxCsgDepth) + " levels");
      return out;
    }
    if (++count_ > kMaxCsgNodes) {
      if (count_ == kMaxCsgNodes + 1)
        diag_.error(at, "the CSG tree has more than " + std::to_string(kMaxCsgNodes) + " nodes");
      return out;
    }
    if (!j.is_object() || j.size() != 1) {
      diag_.error(at, j.is_object() ? "a CSG node must have exactly one key (its kind), not " + std::to_string(j.size())
                                    : "a CSG node must be an object, not " + type_name(j));
      return out;
    }
    const std::string& kind = j.begin().key();
    const json& body = j.begin().value();
    const std::string here = at + "/" + escape_pointer(kind);
    if (kind == "sphere") {
      csg::Sphere s;
      Fields f(*this, body, here, {"center", "radius"});
      if (f.ok) s.center = f.vec3("center", true, s.center), s.radius = f.positive("radius");
      out.v = s;
    } else if (kind == "box") {
      csg::Box b;
      Fields f(*this, body, here, {"min", "max"});
      if (f.ok) {
        b.min = f.vec3("min", true, b.min), b.max = f.vec3("max", true, b.max);
        for (int a = 0; a < 3; ++a)
          if (!(b.min[a] < b.max[a]) && body.contains("min") && body.contains("max")) {
            diag_.error(here + "/max", "box min must be below max on every axis (axis " + std::to_string(a) + ": " +
                                           format_number(b.min[a]) + " >= " + format_number(b.max[a]) + ")");
            break;
          }
      }
      out.v = b;
    } else if (kind == "cylinder" || kind == "capsule") {
      Vec3 a{0, 0, 0}, b{0, 0, 1};
      double r = 1;
      Fields f(*this, body, here, {"a", "b", "radius"});
      if (f.ok) {
        a = f.vec3("a", true, a), b = f.vec3("b", true, b), r = f.positive("radius");
        if (kind == "cylinder" && a == b && body.contains("a") && body.contains("b"))
          diag_.error(here + "/b", "cylinder axis end points a and b must differ");
      }
      if (kind == "cylinder") out.v = csg::Cylinder{a, b, r};
      else out.v = csg::Capsule{a, b, r};
    } else if (kind == "torus") {
      csg::Torus t;
      Fields f(*this, body, here, {"center", "axis", "major_radius", "minor_radius"});
      if (f.ok) {
        t.center = f.vec3("center", true, t.center);
        t.axis = f.vec3("axis", false, t.axis);
        if (!(t.axis.norm() > 0)) diag_.error(here + "/axis", "torus axis must be a nonzero vector");
        t.major_radius = f.positive("major_radius");
        t.minor_radius = f.positive("minor_radius");
        if (t.minor_radius > 0 && t.major_radius > 0 && !(t.minor_radius < t.major_radius))
          diag_.error(here + "/minor_radius", "minor_radius must be below major_radius (a ring torus)");
      }
      out.v = t;
    } else if (kind == "mesh") {
      csg::MeshSolid m;
      Fields f(*this, body, here, {"path"});
      if (f.ok) {
        if (!body.contains("path")) diag_.error(here, "missing key 'path'");
        else if (!body["path"].is_string() || body["path"].get_ref<const std::string&>().empty())
          diag_.error(here + "/path", "must be a non-empty string, not " + type_name(body["path"]));
        else m.path = body["path"].get<std::string>();
      }
      out.v = std::move(m);
    } else if (kind == "milling") {
      out.v = milling(body, here);
    } else if (kind == "union" || kind == "intersection" || kind == "difference") {
      std::vector<csg::Node> kids;
      if (!body.is_array() || body.empty()) {
        diag_.error(here, "must be a non-empty array of CSG nodes, not " + (body.is_array() ? std::string("an empty array") : type_name(body)));
      } else {
        kids.reserve(std::min<std::size_t>(body.size(), kMaxCsgNodes));
        for (std::size_t i = 0; i < body.size() && count_ <= kMaxCsgNodes; ++i)
          kids.push_back(node(body[i], here + "/" + std::to_string(i), depth + 1));
      }
      if (kind == "union") out.v = csg::Union{std::move(kids)};
      else if (kind == "intersection") out.v = csg::Intersection{std::move(kids)};
      else out.v = csg::Difference{std::move(kids)};
    } else if (kind == "transform") {
      csg::Transform t;
      Fields f(*this, body, here, {"translate", "rotate_deg", "scale", "child"});
      if (f.ok) {
        t.translate = f.vec3("translate", false, t.translate);
        t.rotate_deg = f.vec3("rotate_deg", false, t.rotate_deg);
        if (body.contains("scale")) {
          const json& s = body["scale"];
          if (s.is_number()) {
            const double v = f.positive("scale");
            t.scale = Vec3(v, v, v);
          } else {
            t.scale = f.vec3("scale", false, t.scale);
            for (int a = 0; a < 3; ++a)
              if (s.is_array() && !(t.scale[a] > 0)) {
                diag_.error(here + "/scale/" + std::to_string(a), "scale factors must be > 0, not " + format_number(t.scale[a]));
                break;
              }
          }
        }
        if (!body.contains("child")) diag_.error(here, "missing key 'child'");
        else t.child.push_back(node(body["child"], here + "/child", depth + 1));
      }
      out.v = std::move(t);
    } else {
      diag_.unknown_value(here, kind, node_kinds());
    }
    return out;
  }

 private:
  // The keys of one node body: an object with only the listed keys.
  struct Fields {
    CsgParser& p;
    const json& body;
    std::string at;
    bool ok = false;
    Fields(CsgParser& parser, const json& b, const std::string& pointer, const std::vector<std::string>& known)
        : p(parser), body(b), at(pointer) {
      if (!b.is_object()) {
        p.diag_.error(at, "must be an object, not " + type_name(b));
        return;
      }
      ok = true;
      for (auto it = b.begin(); it != b.end(); ++it)
        if (std::find(known.begin(), known.end(), it.key()) == known.end())
          p.diag_.unknown_key(at + "/" + escape_pointer(it.key()), it.key(), known);
    }
    std::optional<double> number_at(const json& v, const std::string& ptr) {
      if (!v.is_number()) {
        p.diag_.error(ptr, "must be a number, not " + type_name(v));
        return std::nullopt;
      }
      const double d = v.get<double>();
      if (!std::isfinite(d)) {
        p.diag_.error(ptr, "must be a finite number, not " + format_number(d));
        return std::nullopt;
      }
      return d;
    }
    Vec3 vec3(const std::string& key, bool required, Vec3 fallback) {
      if (!body.contains(key)) {
        if (required) p.diag_.error(at, "missing key '" + key + "'");
        return fallback;
      }
      return p.vec3_at(body[key], at + "/" + key, fallback);
    }
    double positive(const std::string& key) {
      if (!body.contains(key)) {
        p.diag_.error(at, "missing key '" + key + "'");
        return 1;
      }
      const auto d = number_at(body[key], at + "/" + key);
      if (!d) return 1;
      if (!(*d > 0)) {
        p.diag_.error(at + "/" + key, "must be > 0, not " + format_number(*d));
        return 1;
      }
      return *d;
    }
  };

  Vec3 vec3_at(const json& v, const std::string& ptr, Vec3 fallback) {
    std::array<double, 3> a{fallback[0], fallback[1], fallback[2]};
    read_number3(v, ptr, diag_, a);
    return Vec3(a[0], a[1], a[2]);
  }

  csg::Milling milling(const json& body, const std::string& here) {
    csg::Milling m;
    Fields f(*this, body, here, {"tool", "path"});
    if (!f.ok) return m;
    if (!body.contains("tool")) {
      diag_.error(here, "missing key 'tool'");
    } else {
      const std::string tp = here + "/tool";
      Fields t(*this, body["tool"], tp, {"type", "radius", "length"});
      if (t.ok) {
        const json& tool = body["tool"];
        if (!tool.contains("type")) diag_.error(tp, "missing key 'type'");
        else if (!tool["type"].is_string()) diag_.error(tp + "/type", "must be a string, not " + type_name(tool["type"]));
        else if (tool["type"] == "ball") m.tool.type = csg::MillingTool::Type::Ball;
        else if (tool["type"] == "flat") m.tool.type = csg::MillingTool::Type::Flat;
        else diag_.unknown_value(tp + "/type", tool["type"].get<std::string>(), {"ball", "flat"});
        m.tool.radius = t.positive("radius");
        m.tool.length = t.positive("length");
        if (m.tool.type == csg::MillingTool::Type::Ball && tool.contains("radius") && tool.contains("length") &&
            m.tool.length < 2 * m.tool.radius)
          diag_.error(tp + "/length", "a ball tool's length must be at least its diameter (2 * radius)");
      }
    }
    if (!body.contains("path")) {
      diag_.error(here, "missing key 'path'");
      return m;
    }
    const json& path = body["path"];
    const std::string pp = here + "/path";
    if (!path.is_array()) {
      diag_.error(pp, "must be an array of [x, y, z] points, not " + type_name(path));
      return m;
    }
    if (path.size() < 2) {
      diag_.error(pp, "a milling path needs at least 2 points, not " + std::to_string(path.size()));
      return m;
    }
    if ((path_points_ += path.size()) > kMaxCsgPathPoints) {
      diag_.error(pp, "the milling paths have more than " + std::to_string(kMaxCsgPathPoints) + " points in total");
      return m;
    }
    m.path.reserve(path.size());
    const std::size_t before = diag_.items().size();
    for (std::size_t i = 0; i < path.size() && diag_.items().size() < before + 20; ++i)
      m.path.push_back(vec3_at(path[i], pp + "/" + std::to_string(i), Vec3(0, 0, 0)));
    return m;
  }

  Diagnostics& diag_;
  std::size_t count_ = 0;
  std::size_t path_points_ = 0;
};

}  // namespace

CsgTree parse_csg(const json& node, const std::string& pointer, Diagnostics& diag) {
  CsgParser p(diag);
  CsgTree tree;
  tree.root = p.node(node, pointer, 1);
  return tree;
}

}  // namespace meshprep::config
