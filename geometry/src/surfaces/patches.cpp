#include "geri/geometry/patches.h"

#include "geri/core/cubic_basis.h"
#include "geri/core/error.h"
#include "geri/geometry/subdivide.h"
#include "common/vec3d.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <unordered_map>

namespace geri {

namespace {

using detail::Vec3d;
using Grid = std::array<Vec3d, 16>;  // a patch's control points, 4·row + column, Bézier form

// The cubic Bernstein weights at t and their derivatives.
void bernstein(double t, double w[4], double dw[4]) {
  const double s = 1 - t;
  w[0] = s * s * s, w[1] = 3 * t * s * s, w[2] = 3 * t * t * s, w[3] = t * t * t;
  dw[0] = -3 * s * s, dw[1] = 3 * s * (s - 2 * t), dw[2] = 3 * t * (2 * s - t), dw[3] = 3 * t * t;
}

struct Sample {
  Vec3d position, du, dv;
};

Sample evaluate(const Grid& g, double u, double v) {
  double wu[4], dwu[4], wv[4], dwv[4];
  bernstein(u, wu, dwu);
  bernstein(v, wv, dwv);
  Sample s;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const Vec3d& p = g[4 * r + c];
      s.position += p * (wv[r] * wu[c]);
      s.du += p * (wv[r] * dwu[c]);
      s.dv += p * (dwv[r] * wu[c]);
    }
  return s;
}

// The unit normal ∂P/∂u × ∂P/∂v at (u, v). Where it vanishes against the tangents' size — a
// corner whose boundary collapses to a point, or where the tangents are parallel — the normal is
// the limit from inside: the one a little way towards the patch centre, stepping further in until
// it is defined. A patch degenerate everywhere gets the zero vector (the mesh's faces there have
// no area either).
Vec3d patchNormal(const Grid& g, double u, double v) {
  for (double step : {0.0, 1e-6, 1e-4, 1e-2, 0.1}) {
    const Sample s = evaluate(g, u + step * (0.5 - u), v + step * (0.5 - v));
    const Vec3d n = cross(s.du, s.dv);
    const double scale = dot(s.du, s.du) + dot(s.dv, s.dv);
    if (length(n) > 1e-10 * scale && scale > 0) return n * (1 / length(n));
  }
  return {};
}

// The Bézier form of a uniform B-spline patch: each row's segment converted along u, then each
// column along v, by the curve conversion (core/cubic_basis.h).
Grid bsplineToBezier(const Grid& b) {
  auto convert = [](const std::array<Vec3d, 4>& four) {
    std::vector<std::array<double, 3>> c;
    for (const Vec3d& p : four) c.push_back({p.x, p.y, p.z});
    const auto z = toBezierControls<3>(CubicBasis::BSpline, c);
    std::array<Vec3d, 4> out;
    for (int k = 0; k < 4; ++k) out[k] = {z[k][0], z[k][1], z[k][2]};
    return out;
  };
  Grid rows;
  for (int r = 0; r < 4; ++r) {
    const auto c = convert({b[4 * r], b[4 * r + 1], b[4 * r + 2], b[4 * r + 3]});
    for (int k = 0; k < 4; ++k) rows[4 * r + k] = c[k];
  }
  Grid out;
  for (int c = 0; c < 4; ++c) {
    const auto col = convert({rows[c], rows[4 + c], rows[8 + c], rows[12 + c]});
    for (int k = 0; k < 4; ++k) out[4 * k + c] = col[k];
  }
  return out;
}

double polygonLength(const std::array<Vec3d, 4>& p) {
  return length(p[1] - p[0]) + length(p[2] - p[1]) + length(p[3] - p[2]);
}

// Segments of at most `edgeLength` along a control polygon of `length`; throws (naming the
// patch) past kMaxPatchRate rather than quietly tessellating coarser than asked.
int rateFor(double length, double edgeLength, size_t patch, const std::string& source) {
  const double n = std::max(1.0, std::ceil(length / edgeLength));
  if (n > kMaxPatchRate) {
    char message[160];
    std::snprintf(message, sizeof message, "an edge length of %g would take %.0f segments along patch %zu; at most %d",
                  edgeLength, n, patch, kMaxPatchRate);
    throw InputError(SourceLocation{source, 0, 0, "edge_length"}, message);
  }
  return int(n);
}

// A patch side: its 4 control points in the order of the patch's parameter along it.
std::array<Vec3d, 4> side(const Grid& g, int which) {
  switch (which) {
    case 0: return {g[0], g[1], g[2], g[3]};        // v = 0, along u
    case 1: return {g[3], g[7], g[11], g[15]};      // u = 1, along v
    case 2: return {g[12], g[13], g[14], g[15]};    // v = 1, along u
    default: return {g[0], g[4], g[8], g[12]};      // u = 0, along v
  }
}

// Boundary curves, evaluated once per distinct curve and rate, in a canonical direction (the
// lexicographically smaller of the two orders of its control points), so that two patches
// sharing a side get the same points bit for bit.
class BoundaryCurves {
 public:
  struct Curve {
    std::array<Vec3d, 4> points;  // canonical order
    bool reversed;                // the patch's order is the reverse of the canonical one
  };

  static Curve canonical(const std::array<Vec3d, 4>& p) {
    const std::array<Vec3d, 4> r{p[3], p[2], p[1], p[0]};
    auto key = [](const std::array<Vec3d, 4>& q) {
      std::array<double, 12> k;
      for (int i = 0; i < 4; ++i) k[3 * i] = q[i].x, k[3 * i + 1] = q[i].y, k[3 * i + 2] = q[i].z;
      return k;
    };
    return key(r) < key(p) ? Curve{r, true} : Curve{p, false};
  }

  // The vertex indices of the curve's rate + 1 samples, in the patch's order.
  std::vector<uint32_t> samples(const Curve& curve, int rate, PolygonMesh& mesh) {
    std::vector<uint32_t> ids(size_t(rate) + 1);
    for (int m = 0; m <= rate; ++m) {
      const double t = double(m) / rate;
      double w[4], dw[4];
      bernstein(t, w, dw);
      Vec3d p;
      for (int k = 0; k < 4; ++k) p += curve.points[k] * w[k];
      ids[curve.reversed ? rate - m : m] = vertex(detail::toVec3f(p), mesh);
    }
    return ids;
  }

 private:
  // Boundary points are welded by their exact coordinates: shared corners and collapsed sides
  // become one vertex.
  uint32_t vertex(Vec3f p, PolygonMesh& mesh) {
    if (p.x == 0) p.x = 0;  // -0 and +0 are one point
    if (p.y == 0) p.y = 0;
    if (p.z == 0) p.z = 0;
    std::array<uint32_t, 3> key;
    std::memcpy(key.data(), &p, sizeof key);
    auto [it, inserted] = index_.emplace(key, uint32_t(mesh.positions.size()));
    if (inserted) mesh.positions.push_back(p);
    return it->second;
  }
  std::map<std::array<uint32_t, 3>, uint32_t> index_;
};

// One patch's faces: a grid of rates (nu, nv) inside, its four sides at their own rates. Where
// the sides agree with the grid it is a regular grid of quads; otherwise the inner grid is
// stitched to each side by a strip of triangles that advances along whichever of the two rows is
// behind.
class PatchTessellator {
 public:
  PatchTessellator(const Grid& g, uint32_t patch, PolygonMesh& mesh, std::vector<uint32_t>* facePatch)
      : g_(g), patch_(patch), mesh_(mesh), facePatch_(facePatch) {
    // Faces smaller than float resolution at the patch's size are rounding noise (a patch, or a
    // side, collapsed to a point): twice their area below (10⁻⁶·diagonal)² counts as none.
    Vec3d lo = g[0], hi = g[0];
    for (const Vec3d& p : g) {
      lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
      hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    minDoubleArea_ = 1e-12 * dot(hi - lo, hi - lo);
  }

  void tessellate(int nu, int nv, const std::array<std::vector<uint32_t>, 4>& sides) {
    const int e0 = int(sides[0].size()) - 1, e1 = int(sides[1].size()) - 1;
    const int e2 = int(sides[2].size()) - 1, e3 = int(sides[3].size()) - 1;
    if (e0 == nu && e2 == nu && e1 == nv && e3 == nv) {
      regular(nu, nv, sides);
      return;
    }
    nu = std::max(nu, 2), nv = std::max(nv, 2);
    // The inner grid (i, j), 1 ≤ i < nu, 1 ≤ j < nv.
    auto inner = [&](int i, int j) { return innerIds_[size_t(j - 1) * (nu - 1) + (i - 1)]; };
    for (int j = 1; j < nv; ++j)
      for (int i = 1; i < nu; ++i) innerIds_.push_back(sampleInside(double(i) / nu, double(j) / nv));
    auto innerCorner = [&](int i, int j) { return Corner{inner(i, j), gridUv(i, j, nu, nv)}; };
    for (int j = 1; j + 1 < nv; ++j)
      for (int i = 1; i + 1 < nu; ++i)
        face({innerCorner(i, j), innerCorner(i + 1, j), innerCorner(i + 1, j + 1), innerCorner(i, j + 1)});
    // The four strips, each walked counter-clockwise around the patch.
    std::vector<Corner> outer, in;
    auto strip = [&](const std::vector<uint32_t>& ids, bool reverse, auto uvAt, int innerCount, auto innerAt) {
      outer.clear(), in.clear();
      const int e = int(ids.size()) - 1;
      for (int m = 0; m <= e; ++m) {
        const int k = reverse ? e - m : m;
        outer.push_back(Corner{ids[k], uvAt(double(k) / e)});
      }
      for (int b = 0; b < innerCount; ++b) in.push_back(innerAt(reverse ? innerCount - 1 - b : b));
      zipper(outer, in, e, innerCount);
    };
    strip(sides[0], false, [](double t) { return Vec2d{t, 0}; }, nu - 1, [&](int b) { return innerCorner(b + 1, 1); });
    strip(sides[1], false, [](double t) { return Vec2d{1, t}; }, nv - 1, [&](int b) { return innerCorner(nu - 1, b + 1); });
    strip(sides[2], true, [](double t) { return Vec2d{t, 1}; }, nu - 1, [&](int b) { return innerCorner(b + 1, nv - 1); });
    strip(sides[3], true, [](double t) { return Vec2d{0, t}; }, nv - 1, [&](int b) { return innerCorner(1, b + 1); });
  }

 private:
  struct Vec2d {
    double u, v;
  };
  struct Corner {
    uint32_t vertex;
    Vec2d uv;
  };

  static Vec2d gridUv(int i, int j, int nu, int nv) { return {double(i) / nu, double(j) / nv}; }

  uint32_t sampleInside(double u, double v) {
    mesh_.positions.push_back(detail::toVec3f(evaluate(g_, u, v).position));
    return uint32_t(mesh_.positions.size() - 1);
  }

  void regular(int nu, int nv, const std::array<std::vector<uint32_t>, 4>& sides) {
    std::vector<uint32_t> ids(size_t(nu + 1) * (nv + 1));
    auto at = [&](int i, int j) -> uint32_t& { return ids[size_t(j) * (nu + 1) + i]; };
    for (int j = 0; j <= nv; ++j)
      for (int i = 0; i <= nu; ++i) {
        if (j == 0) at(i, j) = sides[0][i];
        else if (j == nv) at(i, j) = sides[2][i];
        else if (i == 0) at(i, j) = sides[3][j];
        else if (i == nu) at(i, j) = sides[1][j];
        else at(i, j) = sampleInside(double(i) / nu, double(j) / nv);
      }
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i)
        face({Corner{at(i, j), gridUv(i, j, nu, nv)}, Corner{at(i + 1, j), gridUv(i + 1, j, nu, nv)},
              Corner{at(i + 1, j + 1), gridUv(i + 1, j + 1, nu, nv)}, Corner{at(i, j + 1), gridUv(i, j + 1, nu, nv)}});
  }

  // Triangles between the outer row (e + 1 corners at parameters m / e) and the inner row (k
  // corners at parameters (b + 1) / (k + 1)), both running the same way: each step advances the
  // row whose next corner comes first, so the triangles follow both rows' spacing.
  void zipper(const std::vector<Corner>& outer, const std::vector<Corner>& in, int e, int k) {
    int a = 0, b = 0;
    while (a < e || b < k - 1) {
      const double nextOuter = a < e ? double(a + 1) / e : INFINITY;
      const double nextInner = b < k - 1 ? double(b + 2) / (k + 1) : INFINITY;
      if (nextOuter <= nextInner) {
        face({outer[a], outer[a + 1], in[b]});
        ++a;
      } else {
        face({outer[a], in[b + 1], in[b]});
        ++b;
      }
    }
  }

  // A face from its corners, leaving out repeated vertices (a collapsed side); faces left with
  // fewer than three corners, or with no area to speak of, are dropped.
  void face(std::initializer_list<Corner> corners) {
    std::vector<Corner> kept;
    for (const Corner& c : corners)
      if (std::none_of(kept.begin(), kept.end(), [&](const Corner& k) { return k.vertex == c.vertex; }))
        kept.push_back(c);
    if (kept.size() < 3) return;
    Vec3d area;  // Newell's normal: twice the vector area
    for (size_t i = 0; i < kept.size(); ++i)
      area += cross(Vec3d(mesh_.positions[kept[i].vertex]), Vec3d(mesh_.positions[kept[(i + 1) % kept.size()].vertex]));
    if (!(length(area) > minDoubleArea_)) return;
    mesh_.faceSizes.push_back(uint32_t(kept.size()));
    for (const Corner& c : kept) {
      mesh_.faceIndices.push_back(c.vertex);
      mesh_.normals.indices.push_back(attribute(c.uv));
      mesh_.uvs.indices.push_back(mesh_.normals.indices.back());
    }
    if (facePatch_) facePatch_->push_back(patch_);
  }

  // The normal and UV at a parameter of this patch, one entry per distinct parameter.
  uint32_t attribute(Vec2d uv) {
    const auto key = std::make_pair(uv.u, uv.v);
    auto [it, inserted] = attributeIndex_.emplace(key, uint32_t(mesh_.normals.values.size()));
    if (inserted) {
      mesh_.normals.values.push_back(detail::toVec3f(patchNormal(g_, uv.u, uv.v)));
      mesh_.uvs.values.push_back(Vec2f(float(uv.u), float(uv.v)));
    }
    return it->second;
  }

  const Grid& g_;
  uint32_t patch_;
  PolygonMesh& mesh_;
  std::vector<uint32_t>* facePatch_;
  std::vector<uint32_t> innerIds_;
  double minDoubleArea_ = 0;
  std::map<std::pair<double, double>, uint32_t> attributeIndex_;
};

}  // namespace

PolygonMesh tessellatePatches(const PatchSet& set, const PatchTessellation& tessellation, const std::string& source,
                              std::vector<uint32_t>* facePatch) {
  if ((tessellation.rate > 0) == (tessellation.edgeLength > 0))
    throw InputError(SourceLocation{source, 0, 0, "tessellation"}, "give a tessellation rate or an edge length, not both or neither");
  if (tessellation.rate > kMaxPatchRate)
    throw InputError(SourceLocation{source, 0, 0, "tessellation"},
                     "a tessellation rate of " + std::to_string(tessellation.rate) + " is more than the most, " +
                         std::to_string(kMaxPatchRate));
  for (size_t i = 0; i < set.points.size(); ++i) {
    const Vec3f& p = set.points[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      throw InputError(SourceLocation{source, 0, 0, "point " + std::to_string(i)}, "coordinates must be finite numbers");
  }
  std::vector<Grid> grids;
  grids.reserve(set.patches.size());
  for (size_t k = 0; k < set.patches.size(); ++k) {
    Grid g;
    for (int i = 0; i < 16; ++i) {
      const uint32_t index = set.patches[k][i];
      if (index >= set.points.size())
        throw InputError(SourceLocation{source, 0, 0, "patch " + std::to_string(k)},
                         "control point index " + std::to_string(index) + " is out of range (there are " +
                             std::to_string(set.points.size()) + " points)");
      g[i] = Vec3d(set.points[index]);
    }
    grids.push_back(set.basis == PatchBasis::BSpline ? bsplineToBezier(g) : g);
  }

  // Rates: sides by their own control polygons, interiors by the longest row or column.
  std::vector<std::array<int, 6>> rates(grids.size());  // sides 0–3, then nu, nv
  double faces = 0;
  for (size_t k = 0; k < grids.size(); ++k) {
    const Grid& g = grids[k];
    if (tessellation.rate > 0) {
      rates[k].fill(tessellation.rate);
    } else {
      for (int s = 0; s < 4; ++s)
        rates[k][s] = rateFor(polygonLength(BoundaryCurves::canonical(side(g, s)).points), tessellation.edgeLength, k, source);
      double lu = 0, lv = 0;
      for (int i = 0; i < 4; ++i) {
        lu = std::max(lu, polygonLength({g[4 * i], g[4 * i + 1], g[4 * i + 2], g[4 * i + 3]}));
        lv = std::max(lv, polygonLength({g[i], g[4 + i], g[8 + i], g[12 + i]}));
      }
      rates[k][4] = rateFor(lu, tessellation.edgeLength, k, source);
      rates[k][5] = rateFor(lv, tessellation.edgeLength, k, source);
    }
    const std::array<int, 6>& r = rates[k];
    faces += 2.0 * std::max(r[4], 2) * std::max(r[5], 2) + r[0] + r[1] + r[2] + r[3];
  }
  if (faces > double(kMaxSubdividedFaces))
    throw InputError(SourceLocation{source, 0, 0, "tessellation"},
                     "tessellating " + std::to_string(grids.size()) + " patches would make about " +
                         std::to_string(size_t(faces)) + " faces; at most " + std::to_string(kMaxSubdividedFaces) +
                         " are allowed (use a coarser rate or a longer edge length)");

  PolygonMesh mesh;
  BoundaryCurves curves;
  if (facePatch) facePatch->clear();
  for (size_t k = 0; k < grids.size(); ++k) {
    std::array<std::vector<uint32_t>, 4> sides;
    for (int s = 0; s < 4; ++s) sides[s] = curves.samples(BoundaryCurves::canonical(side(grids[k], s)), rates[k][s], mesh);
    PatchTessellator(grids[k], uint32_t(k), mesh, facePatch).tessellate(rates[k][4], rates[k][5], sides);
  }
  // Points of patches (or parts) with no area belong to no face: drop them.
  std::vector<uint32_t> newIndex(mesh.positions.size(), UINT32_MAX);
  std::vector<Vec3f> used;
  for (uint32_t& v : mesh.faceIndices) {
    if (newIndex[v] == UINT32_MAX) newIndex[v] = uint32_t(used.size()), used.push_back(mesh.positions[v]);
    v = newIndex[v];
  }
  mesh.positions = std::move(used);
  if (mesh.faceCount() == 0)
    throw InputError(SourceLocation{source, 0, 0, "patches"}, "the patches have no area: every face would be degenerate");
  return mesh;
}

}  // namespace geri
