#include "tests/support/dexel_shapes.h"

#include <algorithm>
#include <cmath>

namespace meshprep::test {

Solid solid_box(const Vec3& lo, const Vec3& hi) {
  return [lo, hi](int a, const Vec3& p) {
    Intervals out;
    for (int x = 0; x < 3; ++x)
      if (x != a && !(p[x] > lo[x] && p[x] < hi[x])) return out;
    Vec3 nl(0, 0, 0), nh(0, 0, 0);
    nl[a] = -1, nh[a] = 1;
    out.push_back({lo[a], hi[a], nl, nh});
    return out;
  };
}

Solid solid_sphere(const Vec3& center, double radius) {
  return [center, radius](int a, const Vec3& p) {
    Intervals out;
    double d2 = 0;
    for (int x = 0; x < 3; ++x)
      if (x != a) d2 += (p[x] - center[x]) * (p[x] - center[x]);
    if (!(d2 < radius * radius)) return out;
    const double w = std::sqrt(radius * radius - d2);
    Vec3 q0 = p, q1 = p;
    q0[a] = center[a] - w, q1[a] = center[a] + w;
    out.push_back({q0[a], q1[a], (q0 - center) / radius, (q1 - center) / radius});
    return out;
  };
}

Solid solid_cylinder_z(double cx, double cy, double radius, double z0, double z1) {
  return [=](int a, const Vec3& p) {
    Intervals out;
    if (a == 2) {
      const double d2 = (p[0] - cx) * (p[0] - cx) + (p[1] - cy) * (p[1] - cy);
      if (d2 < radius * radius) out.push_back({z0, z1, Vec3(0, 0, -1), Vec3(0, 0, 1)});
      return out;
    }
    if (!(p[2] > z0 && p[2] < z1)) return out;
    const int o = 1 - a;  // the other horizontal axis
    const double co = o == 0 ? cx : cy, ca = a == 0 ? cx : cy;
    const double dd = p[o] - co;
    if (!(dd * dd < radius * radius)) return out;
    const double w = std::sqrt(radius * radius - dd * dd);
    Vec3 n0(0, 0, 0), n1(0, 0, 0);
    n0[a] = -w / radius, n0[o] = dd / radius;
    n1[a] = w / radius, n1[o] = dd / radius;
    out.push_back({ca - w, ca + w, n0, n1});
    return out;
  };
}

Intervals unite(const Intervals& a, const Intervals& b) {
  Intervals all(a);
  all.insert(all.end(), b.begin(), b.end());
  std::sort(all.begin(), all.end(), [](const Interval& x, const Interval& y) { return x.lo < y.lo; });
  Intervals out;
  for (const Interval& iv : all) {
    if (!out.empty() && iv.lo <= out.back().hi) {
      if (iv.hi > out.back().hi) out.back().hi = iv.hi, out.back().n_hi = iv.n_hi;
    } else {
      out.push_back(iv);
    }
  }
  return out;
}

Intervals subtract(const Intervals& a, const Intervals& b) {
  Intervals out;
  for (Interval cur : a) {
    bool alive = true;
    for (const Interval& cut : b) {
      if (cut.hi <= cur.lo || cut.lo >= cur.hi) continue;
      if (cut.lo > cur.lo) out.push_back({cur.lo, cut.lo, cur.n_lo, -cut.n_lo});
      if (cut.hi < cur.hi) {
        cur.lo = cut.hi, cur.n_lo = -cut.n_hi;
      } else {
        alive = false;
        break;
      }
    }
    if (alive) out.push_back(cur);
  }
  return out;
}

Solid solid_union(Solid a, Solid b) {
  return [a, b](int ax, const Vec3& p) { return unite(a(ax, p), b(ax, p)); };
}
Solid solid_difference(Solid a, Solid b) {
  return [a, b](int ax, const Vec3& p) { return subtract(a(ax, p), b(ax, p)); };
}

}  // namespace meshprep::test
