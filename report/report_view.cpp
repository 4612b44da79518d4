// The report's 3D view (report_view.h): the display copy (the mesh, or its vertex clustering on a
// grid, Rossignac & Borrel 1993), the worst faces, and the page fragment with its script.
#include "report/report_view.h"

#include "pipeline/core/geometry.h"
#include "pipeline/core/mesh_build.h"
#include "report/json_text.h"
#include "report/report_html.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace meshprep::report {

namespace {

Vec3 point(const TriangleSoup& s, std::uint32_t i) { return {s.positions[3 * i], s.positions[3 * i + 1], s.positions[3 * i + 2]}; }

std::uint16_t region_of(const TriangleSoup& s, std::size_t t) { return static_cast<std::uint16_t>(std::clamp(s.region(t), 0, 65535)); }

// The k faces with the largest (or smallest) value, worst first.
std::vector<ReportView::Face> worst(const TriangleSoup& f, const std::vector<float>& values, bool largest) {
  std::vector<std::uint32_t> order(values.size());
  std::iota(order.begin(), order.end(), 0u);
  const std::size_t k = std::min(kWorstFaces, order.size());
  auto worse = [&](std::uint32_t a, std::uint32_t b) {
    return largest ? values[a] > values[b] || (values[a] == values[b] && a < b) : values[a] < values[b] || (values[a] == values[b] && a < b);
  };
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(), worse);
  std::vector<ReportView::Face> out;
  for (std::size_t i = 0; i < k; ++i) {
    ReportView::Face face{order[i], values[order[i]], {}};
    for (int c = 0; c < 3; ++c)
      for (int a = 0; a < 3; ++a) face.corners[3 * c + a] = static_cast<float>(f.positions[3 * f.triangles[3 * order[i] + c] + a]);
    out.push_back(face);
  }
  return out;
}

// Vertex clustering at cell h: every vertex goes to its grid cell's mean; faces whose three
// cells differ survive, once per cell triple, with the worst values of the faces merged.
void cluster(const TriangleSoup& f, const QualityFaceFields& fields, double h, const Vec3& lo, ReportView& v) {
  const std::size_t nv = f.vertex_count(), nf = f.triangle_count();
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(nv);
  for (std::size_t i = 0; i < nv; ++i) {
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a) key = (key << 21) | (static_cast<std::uint64_t>((f.positions[3 * i + a] - lo[a]) / h) & 0x1FFFFF);
    keyed[i] = {key, static_cast<std::uint32_t>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  std::vector<std::uint32_t> cell_of(nv);
  std::vector<double> sum;
  std::vector<std::uint32_t> count;
  for (std::size_t i = 0; i < nv; ++i) {
    if (i == 0 || keyed[i].first != keyed[i - 1].first) sum.insert(sum.end(), {0, 0, 0}), count.push_back(0);
    const std::size_t c = count.size() - 1;
    cell_of[keyed[i].second] = static_cast<std::uint32_t>(c);
    for (int a = 0; a < 3; ++a) sum[3 * c + a] += f.positions[3 * keyed[i].second + a];
    ++count[c];
  }
  v.positions.resize(sum.size());
  for (std::size_t c = 0; c < count.size(); ++c)
    for (int a = 0; a < 3; ++a) v.positions[3 * c + a] = static_cast<float>(sum[3 * c + a] / count[c]);
  const bool dev = fields.normal_deviation_deg.size() == nf;
  std::unordered_map<std::uint64_t, std::uint32_t> seen;
  seen.reserve(nf);
  for (std::size_t t = 0; t < nf; ++t) {
    std::uint32_t c[3] = {cell_of[f.triangles[3 * t]], cell_of[f.triangles[3 * t + 1]], cell_of[f.triangles[3 * t + 2]]};
    if (c[0] == c[1] || c[1] == c[2] || c[0] == c[2]) continue;
    std::rotate(c, std::min_element(c, c + 3), c + 3);  // the same triple, orientation kept
    const std::uint64_t key = (static_cast<std::uint64_t>(c[0]) * 0x9E3779B97F4A7C15ull) ^ (static_cast<std::uint64_t>(c[1]) << 32 | c[2]);
    auto [it, fresh] = seen.try_emplace(key, static_cast<std::uint32_t>(v.region.size()));
    if (fresh) {
      v.triangles.insert(v.triangles.end(), {c[0], c[1], c[2]});
      v.region.push_back(region_of(f, t));
      v.min_angle_deg.push_back(fields.min_angle_deg[t]);
      if (dev) v.normal_deviation_deg.push_back(fields.normal_deviation_deg[t]);
    } else {
      const std::uint32_t d = it->second;
      v.min_angle_deg[d] = std::min(v.min_angle_deg[d], fields.min_angle_deg[t]);
      if (dev) v.normal_deviation_deg[d] = std::max(v.normal_deviation_deg[d], fields.normal_deviation_deg[t]);
    }
  }
}

std::string base64(const void* data, std::size_t bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((bytes + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes; i += 3) {
    const std::uint32_t n = (std::uint32_t{p[i]} << 16) | (i + 1 < bytes ? std::uint32_t{p[i + 1]} << 8 : 0) | (i + 2 < bytes ? p[i + 2] : 0);
    out += k[(n >> 18) & 63];
    out += k[(n >> 12) & 63];
    out += i + 1 < bytes ? k[(n >> 6) & 63] : '=';
    out += i + 2 < bytes ? k[n & 63] : '=';
  }
  return out;
}

template <class T>
std::string data_block(const char* id, const std::vector<T>& v) {
  return std::string("<script type=\"application/octet-stream\" id=\"") + id + "\">" + base64(v.data(), v.size() * sizeof(T)) + "</script>\n";
}

bool read_file(const std::string& path, std::string& out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  out = s.str();
  return !out.empty();
}

// The script: decodes the blocks, builds one non-indexed geometry with a colour per face, orbit
// controls, the switch, the legend and the worst-face markers; then counts the drawn pixels
// (data-drawn on the canvas) so a headless browser can tell that the view rendered, and the time
// that took (data-ms on the view).
constexpr const char* kViewScript = R"JS(
(function () {
  const root = document.getElementById('view');
  const meta = JSON.parse(document.getElementById('view-meta').textContent);
  function block(id, Type) {
    const el = document.getElementById(id);
    if (!el) return null;
    const s = atob(el.textContent.trim());
    const u = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) u[i] = s.charCodeAt(i);
    return new Type(u.buffer);
  }
  const P = block('view-positions', Float32Array), T = block('view-triangles', Uint32Array);
  const D = block('view-deviation', Float32Array), A = block('view-angle', Float32Array), R = block('view-region', Uint16Array);
  const nf = T.length / 3;
  const canvas = document.getElementById('view-canvas');
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({canvas: canvas, antialias: true, preserveDrawingBuffer: true});
  } catch (e) {
    root.dataset.error = 'WebGL unavailable: ' + e.message;
    document.getElementById('view-note').textContent = 'The 3D view needs WebGL, which this browser does not offer.';
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
  renderer.setClearColor(0xffffff, 1);
  const scene = new THREE.Scene();
  const pos = new Float32Array(nf * 9), col = new Float32Array(nf * 9);
  for (let f = 0; f < nf; ++f)
    for (let c = 0; c < 3; ++c)
      for (let a = 0; a < 3; ++a) pos[9 * f + 3 * c + a] = P[3 * T[3 * f + c] + a];
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  geometry.setAttribute('color', new THREE.BufferAttribute(col, 3));
  geometry.computeVertexNormals();
  geometry.computeBoundingSphere();
  const material = new THREE.MeshLambertMaterial({vertexColors: THREE.VertexColors, side: THREE.DoubleSide});
  scene.add(new THREE.Mesh(geometry, material));
  // Worst faces: their edges drawn over the surface, red (deviation) and black (angle).
  function outline(list, colour) {
    if (!list.length) return;
    const p = new Float32Array(list.length * 18);
    list.forEach(function (w, i) {
      const e = [0, 1, 1, 2, 2, 0];
      for (let k = 0; k < 6; ++k)
        for (let a = 0; a < 3; ++a) p[18 * i + 3 * k + a] = w.corners[3 * e[k] + a];
    });
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(p, 3));
    const lines = new THREE.LineSegments(g, new THREE.LineBasicMaterial({color: colour, depthTest: false}));
    lines.renderOrder = 1;
    scene.add(lines);
  }
  outline(meta.worst_deviation, 0xd00000);
  outline(meta.worst_angle, 0x000000);
  const s = geometry.boundingSphere;
  const camera = new THREE.PerspectiveCamera(35, canvas.clientWidth / canvas.clientHeight, s.radius / 100, s.radius * 100);
  // Far enough that the bounding sphere fits the narrower field of view, with a margin.
  const fov = Math.min(35, 2 * Math.atan(Math.tan(35 * Math.PI / 360) * camera.aspect) * 180 / Math.PI);
  const away = new THREE.Vector3(1.6, -2.2, 1.4).normalize().multiplyScalar(1.1 * s.radius / Math.sin(fov * Math.PI / 360));
  camera.position.copy(s.center).add(away);
  camera.up.set(0, 0, 1);
  const light = new THREE.DirectionalLight(0xffffff, 0.75);
  camera.add(light);
  scene.add(camera);
  scene.add(new THREE.AmbientLight(0xffffff, 0.4));
  const controls = new THREE.OrbitControls(camera, canvas);
  controls.target.copy(s.center);
  controls.update();
  // Colours: a blue-to-red ramp over [lo, hi]; regions from a fixed palette.
  const palette = [0x4e79a7, 0xf28e2b, 0xe15759, 0x76b7b2, 0x59a14f, 0xedc948, 0xb07aa1, 0xff9da7, 0x9c755f, 0xbab0ac];
  function ramp(t, out, o) {
    t = Math.min(1, Math.max(0, t));
    out[o] = Math.min(1, 2 * t); out[o + 1] = 1 - Math.abs(2 * t - 1) * 0.85; out[o + 2] = Math.min(1, 2 - 2 * t);
  }
  const legend = document.getElementById('view-legend');
  function paint(mode) {
    let lo = 0, hi = 1, values = null, invert = false;
    if (mode === 'deviation') { values = D; hi = meta.deviation_scale_deg; }
    if (mode === 'angle') { values = A; hi = 60; invert = true; }
    const rgb = [0, 0, 0];
    for (let f = 0; f < nf; ++f) {
      if (values) {
        const t = (values[f] - lo) / (hi - lo);
        ramp(invert ? 1 - t : t, rgb, 0);
      } else {
        const c = palette[R[f] % palette.length];
        rgb[0] = ((c >> 16) & 255) / 255; rgb[1] = ((c >> 8) & 255) / 255; rgb[2] = (c & 255) / 255;
      }
      for (let k = 0; k < 3; ++k) for (let a = 0; a < 3; ++a) col[9 * f + 3 * k + a] = rgb[a];
    }
    geometry.attributes.color.needsUpdate = true;
    if (values)
      legend.innerHTML = '<span>' + (invert ? hi : lo) + '°</span><span class="ramp' + (invert ? ' inv' : '') +
                         '"></span><span>' + (invert ? lo : hi) + '°' + (mode === 'deviation' ? ' and more' : '') + '</span>';
    else
      legend.innerHTML = meta.region_names.map(function (n, i) {
        return '<span class="swatch" style="background:#' + palette[i % palette.length].toString(16).padStart(6, '0') + '"></span>' +
               n.replace(/[&<>"]/g, function (c) { return '&#' + c.charCodeAt(0) + ';'; });
      }).join(' ');
    render();
  }
  function render() { renderer.render(scene, camera); }
  controls.addEventListener('change', render);
  const select = document.getElementById('view-mode');
  if (!D) select.querySelector('option[value="deviation"]').disabled = true;
  select.value = D ? 'deviation' : 'angle';
  select.addEventListener('change', function () { paint(select.value); });
  document.querySelectorAll('[data-face-centre]').forEach(function (button) {
    button.addEventListener('click', function () {
      const c = JSON.parse(button.dataset.faceCentre);
      controls.target.set(c[0], c[1], c[2]);
      camera.position.set(c[0] + 0.3 * s.radius, c[1] - 0.4 * s.radius, c[2] + 0.25 * s.radius);
      controls.update();
      render();
    });
  });
  paint(select.value);
  // Drawn pixels: those not the background.
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight, px = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let drawn = 0;
  for (let i = 0; i < px.length; i += 4) drawn += px[i] !== 255 || px[i + 1] !== 255 || px[i + 2] !== 255;
  canvas.dataset.drawn = drawn;
  root.dataset.ms = Math.round(performance.now());  // from navigation start to the first frame read back
  root.dataset.ready = '1';
})();
)JS";

std::string fixed(double x, const char* f = "%.4g") {
  char buf[48];
  std::snprintf(buf, sizeof buf, f, x);
  return buf;
}

}  // namespace

ReportView make_report_view(const Mesh& mesh, const QualityFaceFields& fields, std::size_t max_faces) {
  const TriangleSoup f = to_soup(mesh);  // the non-deleted elements in order: the order of `fields`
  const std::size_t nf = f.triangle_count();
  ReportView v;
  v.faces = nf;
  v.region_names = region_labels(mesh);
  if (fields.normal_deviation_deg.size() == nf) v.worst_deviation = worst(f, fields.normal_deviation_deg, true);
  if (fields.min_angle_deg.size() == nf) v.worst_angle = worst(f, fields.min_angle_deg, false);
  if (nf <= max_faces || fields.min_angle_deg.size() != nf) {
    v.positions.assign(f.positions.begin(), f.positions.end());
    v.triangles = f.triangles;
    for (std::size_t t = 0; t < nf; ++t) v.region.push_back(region_of(f, t));
    v.min_angle_deg = fields.min_angle_deg;
    v.normal_deviation_deg = fields.normal_deviation_deg;
    return v;
  }
  Vec3 lo(INFINITY), hi(-INFINITY);
  for (std::uint32_t i = 0; i < f.vertex_count(); ++i) lo.minimize(point(f, i)), hi.maximize(point(f, i));
  double area = 0;
  for (std::size_t t = 0; t < nf; ++t) area += geom::triangle_area(point(f, f.triangles[3 * t]), point(f, f.triangles[3 * t + 1]), point(f, f.triangles[3 * t + 2]));
  // A grid of cell h leaves about 2·area / h² faces; coarser until the copy fits.
  double h = std::max(std::sqrt(2 * area / static_cast<double>(max_faces)), (hi - lo).max() / 2e6);
  for (;;) {
    ReportView trial = v;
    cluster(f, fields, h, lo, trial);
    if (trial.region.size() <= max_faces) {
      trial.cell = h;
      return trial;
    }
    h *= 1.25;
  }
}

std::string report_view_html(const ReportView& v, const std::string& three_js, const std::string& orbit_controls_js) {
  nlohmann::json meta;
  double scale = 5;  // the deviation colour scale: up to the 99th percentile of the shown faces, at least 5°
  if (!v.normal_deviation_deg.empty()) {
    std::vector<float> d = v.normal_deviation_deg;
    const std::size_t k = std::min(d.size() - 1, d.size() * 99 / 100);
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
    scale = std::max(5.0, std::ceil(static_cast<double>(d[k])));
  }
  meta["deviation_scale_deg"] = scale;
  meta["region_names"] = v.region_names;
  auto faces = [](const std::vector<ReportView::Face>& list) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& w : list) a.push_back({{"face", w.face}, {"value", w.value}, {"corners", w.corners}});
    return a;
  };
  meta["worst_deviation"] = faces(v.worst_deviation);
  meta["worst_angle"] = faces(v.worst_angle);
  const std::size_t shown = v.triangles.size() / 3;
  std::string note = v.cell > 0 ? "Display copy: " + std::to_string(shown) + " of the output's " + std::to_string(v.faces) +
                                      " faces (vertex clustering on a grid of cell " + fixed(v.cell) +
                                      "; a shown face carries the largest deviation and the smallest angle of the faces merged "
                                      "into it). The marked worst faces are the output's own."
                                : "All " + std::to_string(v.faces) + " faces of the output.";
  std::string s = "<div id=\"view\"><p><label>Colour by <select id=\"view-mode\"><option value=\"deviation\">normal deviation</option>"
                  "<option value=\"angle\">minimum angle</option><option value=\"region\">region</option></select></label> "
                  "<span id=\"view-legend\" class=\"legend\"></span></p>"
                  "<canvas id=\"view-canvas\" width=\"960\" height=\"600\"></canvas><p id=\"view-note\" class=\"note\">" +
                  html_escape(note) +
                  " Drag to orbit, wheel to zoom, right-drag to pan. Red outlines: the faces of largest normal deviation; "
                  "black: of smallest angle.</p>";
  auto table = [&](const std::vector<ReportView::Face>& list, const std::string& title, const char* unit) {
    if (list.empty()) return std::string();
    std::string t = "<table class=\"worst\"><caption>" + html_escape(title) + "</caption><tr><th>face</th><th>value</th><th>centre</th><th></th></tr>";
    for (const auto& w : list) {
      const double c[3] = {(w.corners[0] + w.corners[3] + w.corners[6]) / 3.0, (w.corners[1] + w.corners[4] + w.corners[7]) / 3.0,
                           (w.corners[2] + w.corners[5] + w.corners[8]) / 3.0};
      const std::string centre = "[" + fixed(c[0], "%.6g") + "," + fixed(c[1], "%.6g") + "," + fixed(c[2], "%.6g") + "]";
      t += "<tr><td>" + std::to_string(w.face) + "</td><td>" + fixed(w.value) + unit + "</td><td>" + centre +
           "</td><td><button type=\"button\" data-face-centre=\"" + centre + "\">show</button></td></tr>";
    }
    return t + "</table>";
  };
  s += "<div class=\"pair\">" + table(v.worst_deviation, "Largest normal deviation", "°") +
       table(v.worst_angle, "Smallest angle", "°") + "</div></div>\n";
  std::string meta_text = json_text(meta);  // "</" (a region name) must not end the script element
  for (std::size_t at = meta_text.find("</"); at != std::string::npos; at = meta_text.find("</", at + 3)) meta_text.insert(at + 1, "\\");
  s += "<script type=\"application/json\" id=\"view-meta\">" + meta_text + "</script>\n";
  s += data_block("view-positions", v.positions);
  s += data_block("view-triangles", v.triangles);
  if (!v.normal_deviation_deg.empty()) s += data_block("view-deviation", v.normal_deviation_deg);
  s += data_block("view-angle", v.min_angle_deg);
  s += data_block("view-region", v.region);
  s += "<script>" + three_js + "\n</script>\n<script>" + orbit_controls_js + "\n</script>\n<script>" + kViewScript + "</script>\n";
  return s;
}

std::string view_section_html(const Mesh& mesh, const QualityFaceFields& fields, std::string& why) {
  std::string three, orbit;
  if (!load_three_js(three, orbit, why)) return "<p class=\"note\">No 3D view: " + html_escape(why) + ".</p>";
  return report_view_html(make_report_view(mesh, fields), three, orbit);
}

bool load_three_js(std::string& three_js, std::string& orbit_controls_js, std::string& why) {
  const char* env = std::getenv("MESHPREP_THREE_JS_DIR");
  const std::string dir = env && *env ? env : "/usr/share/javascript/three";
  const std::string a = dir + "/build/three.min.js", b = dir + "/examples/js/controls/OrbitControls.js";
  if (!read_file(a, three_js) || !read_file(b, orbit_controls_js)) {
    why = "no three.js at " + a + " and " + b + " (Debian package libjs-three)";
    return false;
  }
  return true;
}

}  // namespace meshprep::report
