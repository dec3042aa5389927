#include "feature_lines.h"

#include "surface_hit.h"
#include "geri/geometry/curvature.h"
#include "geri/renderer/camera.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <unordered_map>

namespace geri::detail {

namespace {

const VertexAttribute* findAttribute(const TriangleMesh& mesh, const char* name, int components) {
  for (const VertexAttribute& a : mesh.vertexAttributes)
    if (a.name == name && a.components == components && a.values.size() == mesh.positions.size() * size_t(components))
      return &a;
  return nullptr;
}

Vec3f vec3At(const VertexAttribute& a, uint32_t v) {
  return Vec3f(a.values[size_t(v) * 3], a.values[size_t(v) * 3 + 1], a.values[size_t(v) * 3 + 2]);
}

// Where the linear interpolation of f over triangle p crosses zero (f ≥ 0 counts as positive): the
// segment between the two crossed edges, with its endpoints' barycentric coordinates.
bool zeroCrossing(const std::array<Vec3f, 3>& p, const std::array<float, 3>& f, Vec3f& a, Vec3f& b,
                  std::array<float, 3>* mid = nullptr) {
  Vec3f ends[2];
  std::array<float, 3> bary[2];
  int found = 0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    if ((f[size_t(i)] >= 0) == (f[size_t(j)] >= 0)) continue;
    const float t = f[size_t(i)] / (f[size_t(i)] - f[size_t(j)]);
    if (found < 2) {
      ends[found] = p[size_t(i)] + t * (p[size_t(j)] - p[size_t(i)]);
      bary[found] = {0, 0, 0};
      bary[found][size_t(i)] = 1 - t;
      bary[found][size_t(j)] = t;
    }
    ++found;
  }
  if (found != 2) return false;
  a = ends[0];
  b = ends[1];
  if (mid)
    for (int k = 0; k < 3; ++k) (*mid)[size_t(k)] = 0.5f * (bary[0][size_t(k)] + bary[1][size_t(k)]);
  return true;
}

// The gradient of the linear interpolant of f over triangle p (zero for a degenerate triangle).
Vec3f faceGradient(const std::array<Vec3f, 3>& p, const std::array<float, 3>& f) {
  const Vec3f n = cross(p[1] - p[0], p[2] - p[0]);
  const float twiceArea = length(n);
  if (!(twiceArea > 0)) return Vec3f(0.0f);
  const Vec3f u = n / twiceArea;
  // ∇λ_i = u × (edge opposite i, counter-clockwise) / 2A.
  return (f[0] * cross(u, p[2] - p[1]) + f[1] * cross(u, p[0] - p[2]) + f[2] * cross(u, p[1] - p[0])) / twiceArea;
}

struct WeldKey {
  uint32_t x, y, z;
  bool operator==(const WeldKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct WeldHash {
  size_t operator()(const WeldKey& k) const {
    return size_t(k.x) * 73856093u ^ size_t(k.y) * 19349663u ^ size_t(k.z) * 83492791u;
  }
};

WeldKey weldKey(const Vec3f& p) {
  WeldKey k;
  std::memcpy(&k.x, &p.x, 4);
  std::memcpy(&k.y, &p.y, 4);
  std::memcpy(&k.z, &p.z, 4);
  return k;
}

// One edge of the welded mesh: its triangles and, per triangle, the corner it starts at.
struct Edge {
  uint32_t triangles[2];
  uint8_t corners[2];
  int count = 0;
};

// An object's lines: what does not depend on the viewpoint (face normals, the welded edges, the
// ridges and valleys) found once, the rest per viewpoint, so that a frame drawn at several
// moments of its shutter extracts only the view-dependent kinds again. Read-only once built.
class ObjectLines {
 public:
  ObjectLines(const TriangleMesh& mesh, const FeatureLines& lines);
  // Appends the segments seen from `viewpoint` (in the mesh's space), in the order
  // extractFeatureLines() gives.
  void extract(const Vec3f& viewpoint, std::vector<FeatureLineSegment>& out) const;

 private:
  std::array<Vec3f, 3> corners(size_t t) const {
    const auto& P = mesh_.positions;
    const auto& T = mesh_.triangles;
    return {P[T[3 * t]], P[T[3 * t + 1]], P[T[3 * t + 2]]};
  }
  Vec3f cornerNormal(size_t t, int k) const {
    return haveNormals_ ? mesh_.normals[mesh_.triangles[3 * t + size_t(k)]] : faceNormals_[t];
  }
  void addExtremal(const VertexAttribute& k, const VertexAttribute& other, const VertexAttribute& dir, bool ridge,
                   float threshold, FeatureLineKind kind);

  const TriangleMesh& mesh_;
  const FeatureLines& lines_;
  bool haveNormals_ = false;
  std::vector<Vec3f> faceNormals_;
  std::vector<Edge> edges_;  // of the welded mesh, in order of first appearance
  // The curvature attributes, when the lines need them and the mesh has them (and normals).
  const VertexAttribute *k1_ = nullptr, *k2_ = nullptr, *dir1_ = nullptr, *dir2_ = nullptr;
  float diagonal_ = 0;
  std::vector<FeatureLineSegment> ridgesAndValleys_;
};

ObjectLines::ObjectLines(const TriangleMesh& mesh, const FeatureLines& lines) : mesh_(mesh), lines_(lines) {
  const size_t triangleCount = mesh.triangleCount();
  const auto& P = mesh.positions;
  const auto& T = mesh.triangles;
  haveNormals_ = mesh.normals.size() == P.size();
  faceNormals_.resize(triangleCount);
  for (size_t t = 0; t < triangleCount; ++t) {
    const Vec3f n = cross(P[T[3 * t + 1]] - P[T[3 * t]], P[T[3 * t + 2]] - P[T[3 * t]]);
    const float l = length(n);
    faceNormals_[t] = l > 0 ? n / l : Vec3f(0.0f);
  }

  if (lines.silhouette.enabled || lines.boundary.enabled || lines.crease.enabled) {
    std::unordered_map<WeldKey, uint32_t, WeldHash> welded;
    std::vector<uint32_t> weldedId(P.size());
    for (size_t v = 0; v < P.size(); ++v) weldedId[v] = welded.emplace(weldKey(P[v]), uint32_t(welded.size())).first->second;
    std::unordered_map<uint64_t, uint32_t> edgeIndex;
    for (size_t t = 0; t < triangleCount; ++t)
      for (int k = 0; k < 3; ++k) {
        const uint32_t a = weldedId[T[3 * t + size_t(k)]], b = weldedId[T[3 * t + size_t((k + 1) % 3)]];
        if (a == b) continue;
        const uint64_t key = (uint64_t(std::min(a, b)) << 32) | std::max(a, b);
        const auto [it, added] = edgeIndex.emplace(key, uint32_t(edges_.size()));
        if (added) edges_.emplace_back();
        Edge& e = edges_[it->second];
        if (e.count < 2) {
          e.triangles[e.count] = uint32_t(t);
          e.corners[e.count] = uint8_t(k);
        }
        ++e.count;
      }
  }

  if (!lines.needsCurvature()) return;
  k1_ = findAttribute(mesh, curvature_names::kK1, 1);
  k2_ = findAttribute(mesh, curvature_names::kK2, 1);
  dir1_ = findAttribute(mesh, curvature_names::kDir1, 3);
  dir2_ = findAttribute(mesh, curvature_names::kDir2, 3);
  if (!k1_ || !k2_ || !dir1_ || !dir2_ || !haveNormals_) {
    k1_ = k2_ = dir1_ = dir2_ = nullptr;
    return;
  }
  Vec3f lo(INFINITY), hi(-INFINITY);
  for (const Vec3f& p : P) lo = min(lo, p), hi = max(hi, p);
  diagonal_ = length(hi - lo);
  // Ridges (k1, dir1, maxima) and valleys (k2, dir2, minima).
  if (lines.ridge.enabled) addExtremal(*k1_, *k2_, *dir1_, true, lines.ridgeThreshold, FeatureLineKind::Ridge);
  if (lines.valley.enabled) addExtremal(*k2_, *k1_, *dir2_, false, lines.valleyThreshold, FeatureLineKind::Valley);
}

void ObjectLines::addExtremal(const VertexAttribute& k, const VertexAttribute& other, const VertexAttribute& dir,
                              bool ridge, float threshold, FeatureLineKind kind) {
  const size_t triangleCount = mesh_.triangleCount();
  const auto& P = mesh_.positions;
  const auto& T = mesh_.triangles;
  // ∇k per vertex: the area-weighted mean of its triangles' gradients.
  std::vector<Vec3f> gradient(P.size(), Vec3f(0.0f));
  std::vector<float> area(P.size(), 0.0f);
  for (size_t t = 0; t < triangleCount; ++t) {
    const auto p = corners(t);
    const std::array<float, 3> f{k.values[T[3 * t]], k.values[T[3 * t + 1]], k.values[T[3 * t + 2]]};
    const float a = length(cross(p[1] - p[0], p[2] - p[0]));
    const Vec3f grad = faceGradient(p, f) * a;
    for (int c = 0; c < 3; ++c) gradient[T[3 * t + size_t(c)]] += grad, area[T[3 * t + size_t(c)]] += a;
  }
  for (size_t v = 0; v < P.size(); ++v)
    if (area[v] > 0) gradient[v] = gradient[v] / area[v];
  for (size_t t = 0; t < triangleCount; ++t) {
    const auto p = corners(t);
    // Directions are defined up to sign: align the corners' to the first, and e with them.
    std::array<Vec3f, 3> d;
    std::array<float, 3> e;
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = T[3 * t + size_t(c)];
      d[size_t(c)] = vec3At(dir, v);
      if (c > 0 && dot(d[size_t(c)], d[0]) < 0) d[size_t(c)] = -d[size_t(c)];
      e[size_t(c)] = dot(gradient[v], d[size_t(c)]);
    }
    Vec3f a, b;
    std::array<float, 3> mid;
    if (!zeroCrossing(p, e, a, b, &mid)) continue;
    float kMid = 0, otherMid = 0;
    Vec3f dMid(0.0f);
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = T[3 * t + size_t(c)];
      kMid += mid[size_t(c)] * k.values[v];
      otherMid += mid[size_t(c)] * other.values[v];
      dMid += mid[size_t(c)] * d[size_t(c)];
    }
    const float slope = dot(faceGradient(p, e), dMid);
    const bool extremum = ridge ? (kMid > std::fabs(otherMid) && slope < 0) : (kMid < -std::fabs(otherMid) && slope > 0);
    if (extremum && std::fabs(kMid) * diagonal_ >= threshold) ridgesAndValleys_.push_back({a, b, kind});
  }
}

void ObjectLines::extract(const Vec3f& viewpoint, std::vector<FeatureLineSegment>& out) const {
  const TriangleMesh& mesh = mesh_;
  const FeatureLines& lines = lines_;
  const size_t triangleCount = mesh.triangleCount();
  const auto& P = mesh.positions;
  const auto& T = mesh.triangles;
  const bool haveNormals = haveNormals_;
  auto g = [&](const Vec3f& n, const Vec3f& p) { return dot(n, viewpoint - p); };

  // Silhouettes inside triangles, where the normals interpolate.
  if (lines.silhouette.enabled && haveNormals)
    for (size_t t = 0; t < triangleCount; ++t) {
      const auto p = corners(t);
      const std::array<float, 3> f{g(cornerNormal(t, 0), p[0]), g(cornerNormal(t, 1), p[1]), g(cornerNormal(t, 2), p[2])};
      Vec3f a, b;
      if (zeroCrossing(p, f, a, b)) out.push_back({a, b, FeatureLineKind::Silhouette});
    }

  // Boundaries, creases and the silhouettes along sharp edges, edge by edge.
  const float cosCrease = std::cos(lines.creaseAngle * float(M_PI) / 180.0f);
  for (const Edge& e : edges_) {
    const size_t t0 = e.triangles[0];
    const int k0 = e.corners[0];
    const Vec3f a = P[T[3 * t0 + size_t(k0)]], b = P[T[3 * t0 + size_t((k0 + 1) % 3)]];
    if (e.count == 1) {
      if (lines.boundary.enabled) out.push_back({a, b, FeatureLineKind::Boundary});
      continue;
    }
    if (e.count != 2) continue;  // non-manifold: no single pair of sides
    const size_t t1 = e.triangles[1];
    const int k1 = e.corners[1];
    if (lines.crease.enabled && dot(faceNormals_[t0], faceNormals_[t1]) < cosCrease)
      out.push_back({a, b, FeatureLineKind::Crease});
    if (!lines.silhouette.enabled) continue;
    // The second triangle runs the edge the other way: its corner k1 is at b, k1 + 1 at a.
    const Vec3f nA0 = cornerNormal(t0, k0), nA1 = cornerNormal(t0, (k0 + 1) % 3);
    const Vec3f nB0 = cornerNormal(t1, (k1 + 1) % 3), nB1 = cornerNormal(t1, k1);
    if (haveNormals && nA0 == nB0 && nA1 == nB1) continue;  // smooth: the triangles' crossings meet here
    const float gA0 = g(nA0, a), gA1 = g(nA1, b), gB0 = g(nB0, a), gB1 = g(nB1, b);
    // Split [0, 1] at the roots of both sides' g and keep the pieces where the signs differ.
    float cuts[4] = {0, 1, 1, 1};
    int cutCount = 1;
    if ((gA0 < 0) != (gA1 < 0)) cuts[cutCount++] = gA0 / (gA0 - gA1);
    if ((gB0 < 0) != (gB1 < 0)) cuts[cutCount++] = gB0 / (gB0 - gB1);
    cuts[cutCount++] = 1;
    std::sort(cuts, cuts + cutCount);
    for (int i = 0; i + 1 < cutCount; ++i) {
      const float s0 = cuts[i], s1 = cuts[i + 1];
      if (!(s1 > s0)) continue;
      const float m = 0.5f * (s0 + s1);
      const float gA = gA0 + m * (gA1 - gA0), gB = gB0 + m * (gB1 - gB0);
      if ((gA < 0) != (gB < 0)) out.push_back({a + s0 * (b - a), a + s1 * (b - a), FeatureLineKind::Silhouette});
    }
  }

  if (!k1_) return;  // no curvature lines asked for, or no curvature to draw them from
  if (lines.suggestive.enabled) {
    // κ_r per vertex.
    std::vector<float> radial(P.size());
    for (size_t v = 0; v < P.size(); ++v) {
      const Vec3f n = mesh.normals[v];
      const Vec3f toView = normalize(viewpoint - P[v]);
      const Vec3f w = toView - dot(toView, n) * n;
      const float wl = length(w);
      const float c = wl > 1e-6f ? dot(w / wl, vec3At(*dir1_, uint32_t(v))) : 1.0f;
      radial[v] = k1_->values[v] * c * c + k2_->values[v] * (1 - c * c);
    }
    const float scale = diagonal_ * diagonal_;
    for (size_t t = 0; t < triangleCount; ++t) {
      const auto p = corners(t);
      const std::array<float, 3> f{radial[T[3 * t]], radial[T[3 * t + 1]], radial[T[3 * t + 2]]};
      Vec3f a, b;
      if (!zeroCrossing(p, f, a, b)) continue;
      const Vec3f centre = (p[0] + p[1] + p[2]) / 3.0f;
      const Vec3f n = faceNormals_[t];
      const Vec3f toView = viewpoint - centre;
      if (!(dot(n, toView) > 0)) continue;  // only where the surface faces the viewer
      Vec3f w = toView - dot(toView, n) * n;
      const float wl = length(w);
      if (!(wl > 0)) continue;
      w = w / wl;
      const float derivative = dot(faceGradient(p, f), w);
      if (derivative > 0 && derivative * scale >= lines.suggestiveThreshold)
        out.push_back({a, b, FeatureLineKind::Suggestive});
    }
  }
  out.insert(out.end(), ridgesAndValleys_.begin(), ridgesAndValleys_.end());
}

}  // namespace

std::vector<FeatureLineSegment> extractFeatureLines(const TriangleMesh& mesh, const FeatureLines& lines,
                                                    const Vec3f& viewpoint) {
  std::vector<FeatureLineSegment> out;
  ObjectLines(mesh, lines).extract(viewpoint, out);
  return out;
}

namespace {

const FeatureLineStyle& styleOf(const FeatureLines& lines, FeatureLineKind kind) {
  switch (kind) {
    case FeatureLineKind::Silhouette: return lines.silhouette;
    case FeatureLineKind::Boundary: return lines.boundary;
    case FeatureLineKind::Crease: return lines.crease;
    case FeatureLineKind::Suggestive: return lines.suggestive;
    case FeatureLineKind::Ridge: return lines.ridge;
    case FeatureLineKind::Valley: break;
  }
  return lines.valley;
}

// What covers a pixel: the largest coverage; ties by kind, then the earlier object.
struct LineCover {
  float coverage = 0;
  int kind = -1;
  int object = 0;
  Vec3f color{0.0f};
  bool beatenBy(float c, int k, int o) const {
    if (c != coverage) return c > coverage;
    if (k != kind) return k > kind;
    return o < object;
  }
};

// Under motion blur, the lines are drawn at moments of the shutter this far apart (in pixels that
// the fastest bounding-box corner moves on the film between two of them): half a pixel, so that
// the copies of a line of any width merge into an even streak (across a line, its coverage ramps
// over one pixel at each edge; copies half a pixel apart sum to within a few percent of flat).
constexpr float kMomentSpacing = 0.5f;
// ... and at no more than this many moments: the streaks stay even up to 128 pixels of motion;
// past that, the copies part.
constexpr int kMaxMoments = 256;
// The motion is measured at this many times of the shutter: twice as many intervals as the
// placements have time steps (render.cpp's kMotionTimeSteps, 9), so a turn between steps counts.
constexpr int kMotionProbes = 17;
// The pixels are covered tile by tile, the tiles in parallel.
constexpr int kTileSize = 32;

// A segment projected on the film at one moment, with what drawing it needs.
struct FilmSegment {
  Vec3f a, b;            // world space
  float ax, ay, bx, by;  // film positions, pixels
  float za, zb;          // camera-space depths
  float half;            // half the width, pixels
  Vec3f color;
  int kind, object;
  int px0, px1, py0, py1;  // the pixels it may cover, [px0, px1) × [py0, py1), within the image
};

// A moment the lines are drawn at: its time (0 to 1 across the shutter, as Embree's rays and the
// camera samples take it) and the camera then.
struct LineMoment {
  float time;
  Camera camera;
  Vec3f eye;          // the camera's position
  float hiddenShare;  // see drawFeatureLines()
};

// The corners of an object's bounding box, in the space its placement maps from (the world's for
// still meshes and curves); none for an empty shape.
std::vector<Vec3f> boxCorners(const Object& object) {
  Vec3f lo(INFINITY), hi(-INFINITY);
  if (object.kind == ShapeKind::Sphere) {
    lo = Vec3f(-object.radius);
    hi = Vec3f(object.radius);
  } else if (object.kind == ShapeKind::Curve) {
    for (size_t k = 0; k + 3 < object.curveControls.size(); k += 4) {
      const float* c = &object.curveControls[k];
      lo = min(lo, Vec3f(c[0] - c[3], c[1] - c[3], c[2] - c[3]));
      hi = max(hi, Vec3f(c[0] + c[3], c[1] + c[3], c[2] + c[3]));
    }
  } else {
    for (const Vec3f& p : object.mesh.positions) lo = min(lo, p), hi = max(hi, p);
  }
  std::vector<Vec3f> corners;
  if (!(lo.x <= hi.x)) return corners;
  for (int c = 0; c < 8; ++c) corners.emplace_back((c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z);
  return corners;
}

// What moves on the film over the shutter, for drawing lines under motion blur.
struct FilmMotion {
  // How many moments the lines are drawn at: the longest path on the film of a bounding-box
  // corner over the shutter (of every moving object, and of every object when the camera moves:
  // occluders hide lines too) over kMomentSpacing, at least 1 and at most kMaxMoments. 0 without
  // motion blur or when nothing moves: the lines of the opening alone.
  int moments = 0;
  // Where on the film something moves: the boxes (x0, y0, x1, y1) the moving objects' projected
  // bounding boxes sweep, or everywhere (the camera moves, or a corner passes behind it). Outside,
  // every moment looks the same.
  bool everywhere = false;
  std::vector<std::array<float, 4>> regions;
};

FilmMotion filmMotion(const Scene& scene, double shutterOpenSeconds, double shutterSeconds, const EmbreeScene& embree) {
  const RenderSettings& rs = scene.render;
  FilmMotion motion;
  const bool cameraMoves = scene.cameraMotion.animated();
  const bool objectMoves = std::any_of(scene.objects.begin(), scene.objects.end(), [](const Object& o) { return o.moves(); });
  if (!rs.motionBlur() || !(cameraMoves || objectMoves)) return motion;
  motion.everywhere = cameraMoves;
  auto probeTime = [](int j) { return float(j) / float(kMotionProbes - 1); };
  std::vector<PerspectiveCamera> cameras;
  for (int j = 0; j < kMotionProbes; ++j)
    cameras.emplace_back(cameraAt(scene, shutterOpenSeconds + double(probeTime(j)) * shutterSeconds), rs.width, rs.height);
  float longest = 0;
  for (size_t o = 0; o < scene.objects.size(); ++o) {
    const Object& object = scene.objects[o];
    if (!object.moves() && !cameraMoves) continue;
    std::vector<Transform> worldFromObject;
    for (int j = 0; j < kMotionProbes; ++j)
      worldFromObject.push_back(object.moves()                      ? embree.record(o).worldFromObjectAt(probeTime(j))
                                : object.kind == ShapeKind::Sphere ? object.worldFromObject
                                                                   : Transform());
    std::array<float, 4> region{INFINITY, INFINITY, -INFINITY, -INFINITY};
    for (const Vec3f& corner : boxCorners(object)) {
      float path = 0, lastX = 0, lastY = 0;
      bool lastSeen = false;
      for (int j = 0; j < kMotionProbes; ++j) {
        float x, y;
        const bool seen = cameras[size_t(j)].project(worldFromObject[size_t(j)].applyToPoint(corner), x, y);
        if (seen && lastSeen) path += std::hypot(x - lastX, y - lastY);
        if (seen) region = {std::min(region[0], x), std::min(region[1], y), std::max(region[2], x), std::max(region[3], y)};
        motion.everywhere = motion.everywhere || !seen;
        lastSeen = seen, lastX = x, lastY = y;
      }
      longest = std::max(longest, path);
    }
    // Between probes a turning object can bulge past its probed corners: by at most about the
    // path between two probes.
    const float bulge = longest / float(kMotionProbes - 1);
    if (region[0] <= region[2])
      motion.regions.push_back({region[0] - bulge, region[1] - bulge, region[2] + bulge, region[3] + bulge});
  }
  motion.moments = int(std::clamp(std::ceil(longest / kMomentSpacing), 1.0f, float(kMaxMoments)));
  return motion;
}

// Covers, in the pixel tile [tx0, tx1) × [ty0, ty1) (`cover` holds its pixels row by row,
// kTileSize to a row), the pixels within the segment's half width whose cover it beats, where
// the segment's point nearest the pixel is visible(point).
template <class Visible>
void coverTile(const FilmSegment& s, int tx0, int ty0, int tx1, int ty1, LineCover* cover, Visible&& visible) {
  const float dx = s.bx - s.ax, dy = s.by - s.ay, lengthSquared = dx * dx + dy * dy;
  const int xEnd = std::min(s.px1, tx1), yEnd = std::min(s.py1, ty1);
  for (int y = std::max(s.py0, ty0); y < yEnd; ++y)
    for (int x = std::max(s.px0, tx0); x < xEnd; ++x) {
      const float cx = float(x) + 0.5f, cy = float(y) + 0.5f;
      float sParam = lengthSquared > 0 ? ((cx - s.ax) * dx + (cy - s.ay) * dy) / lengthSquared : 0.0f;
      sParam = std::clamp(sParam, 0.0f, 1.0f);
      const float ex = s.ax + sParam * dx - cx, ey = s.ay + sParam * dy - cy;
      const float coverage = std::min(1.0f, s.half + 0.5f - std::sqrt(ex * ex + ey * ey));
      if (!(coverage > 0)) continue;
      LineCover& c = cover[size_t(y - ty0) * size_t(kTileSize) + size_t(x - tx0)];
      if (!c.beatenBy(coverage, s.kind, s.object)) continue;
      // The 3-D point at film parameter s: 1/depth is linear on the film.
      const float denominator = (1 - sParam) * s.zb + sParam * s.za;
      const float t = denominator > 0 ? sParam * s.za / denominator : sParam;
      if (!visible(s.a + t * (s.b - s.a))) continue;
      c = {coverage, s.kind, s.object, s.color};
    }
}

}  // namespace

void drawFeatureLines(const Scene& scene, const FrameState& state, double shutterOpenSeconds, double shutterSeconds,
                      const EmbreeScene& embree, Image& image) {
  const RenderSettings& rs = scene.render;
  std::vector<size_t> drawn;  // the objects with lines
  for (size_t o = 0; o < scene.objects.size(); ++o)
    if (scene.objects[o].kind == ShapeKind::Mesh && scene.objects[o].lines.any()) drawn.push_back(o);
  if (drawn.empty()) return;

  // The moments: the frame's state (the shutter's opening) alone, or spread evenly over the
  // shutter, each in the middle of its share of it. Hidden: a surface more than hiddenShare of
  // the distance (a thousandth, plus two pixels' footprint, for the chords of a tessellated
  // contour) in front of the line point.
  const FilmMotion motion = filmMotion(scene, shutterOpenSeconds, shutterSeconds, embree);
  const int blurMoments = motion.moments;
  std::vector<LineMoment> moments;
  auto addMoment = [&](float time, const Camera& camera) {
    const float pixelAngle = 2.0f * std::tan(camera.fovY * float(M_PI) / 360.0f) / float(rs.height);
    moments.push_back({time, camera, PerspectiveCamera(camera, rs.width, rs.height).position(), 1e-3f + 2.0f * pixelAngle});
  };
  if (blurMoments == 0) addMoment(0.0f, state.camera);
  for (int i = 0; i < blurMoments; ++i) {
    const float time = (float(i) + 0.5f) / float(blurMoments);
    addMoment(time, cameraAt(scene, shutterOpenSeconds + double(time) * shutterSeconds));
  }

  // Each object's lines at each moment, projected: in parallel, each (moment, object) into its
  // own slot, so the order of work does not show. A still object seen by a still camera has the
  // same lines at every moment: found once, in the first moment's slot (as is every object's when
  // there is one moment).
  const bool cameraMoves = scene.cameraMotion.animated();
  auto sameEveryMoment = [&](size_t k) {
    return blurMoments == 0 || (!cameraMoves && !scene.objects[drawn[k]].moves());
  };
  auto slot = [&](size_t m, size_t k) { return sameEveryMoment(k) ? k : m * drawn.size() + k; };
  std::vector<std::unique_ptr<ObjectLines>> objectLines(drawn.size());
  tbb::parallel_for(size_t(0), drawn.size(), [&](size_t k) {
    const Object& object = scene.objects[drawn[k]];
    objectLines[k] = std::make_unique<ObjectLines>(object.mesh, object.lines);
  });
  const int x0 = image.originX, y0 = image.originY, x1 = x0 + image.width, y1 = y0 + image.height;
  std::vector<std::vector<FilmSegment>> projected(moments.size() * drawn.size());
  tbb::parallel_for(size_t(0), projected.size(), [&](size_t item) {
    const size_t m = item / drawn.size(), k = item % drawn.size(), o = drawn[k];
    if (slot(m, k) != item) return;
    const LineMoment& moment = moments[m];
    const Object& object = scene.objects[o];
    const PerspectiveCamera camera(moment.camera, rs.width, rs.height);
    const Vec3f eye = camera.position();
    const bool moving = object.moves();
    // A moving object placed as Embree places it at the moment (its time steps interpolated).
    const Transform worldFromMesh = !moving          ? Transform()
                                    : blurMoments == 0 ? state.worldFromObject[o]
                                                       : embree.record(o).worldFromObjectAt(moment.time);
    const Vec3f viewpoint = moving ? worldFromMesh.inverse().applyToPoint(eye) : eye;
    std::vector<FeatureLineSegment> segments;
    objectLines[k]->extract(viewpoint, segments);
    for (const FeatureLineSegment& s : segments) {
      FilmSegment f;
      f.a = moving ? worldFromMesh.applyToPoint(s.a) : s.a;
      f.b = moving ? worldFromMesh.applyToPoint(s.b) : s.b;
      if (!camera.project(f.a, f.ax, f.ay) || !camera.project(f.b, f.bx, f.by)) continue;
      const FeatureLineStyle& style = styleOf(object.lines, s.kind);
      f.half = 0.5f * style.width;
      f.color = style.color;
      f.kind = int(s.kind);
      f.object = int(o);
      f.za = camera.depth(f.a);
      f.zb = camera.depth(f.b);
      f.px0 = std::max(x0, int(std::floor(std::min(f.ax, f.bx) - f.half - 1)));
      f.px1 = std::min(x1, int(std::ceil(std::max(f.ax, f.bx) + f.half + 1)));
      f.py0 = std::max(y0, int(std::floor(std::min(f.ay, f.by) - f.half - 1)));
      f.py1 = std::min(y1, int(std::ceil(std::max(f.ay, f.by) + f.half + 1)));
      if (f.px0 < f.px1 && f.py0 < f.py1) projected[item].push_back(f);
    }
  });

  // Each tile's segments, in the order of moment, object, segment. Where nothing moves on the
  // film (outside the motion's regions, widened by the widest line and the pixel a line point may
  // lie beyond), every moment is the same: such a tile takes the first moment's (still) lines alone.
  struct TileEntry {
    uint32_t moment, item, segment;  // projected[item][segment] at moments[moment]
  };
  // The tiles are the whole frame's (a crop's pixels fall in the same tiles as in the frame, and
  // are drawn alike), those holding the crop's pixels numbered from its top-left one.
  const int firstTileX = x0 / kTileSize, firstTileY = y0 / kTileSize;
  const int tilesX = (x1 - 1) / kTileSize - firstTileX + 1, tilesY = (y1 - 1) / kTileSize - firstTileY + 1;
  float margin = 0;
  for (size_t o : drawn)
    for (FeatureLineKind kind : {FeatureLineKind::Valley, FeatureLineKind::Ridge, FeatureLineKind::Suggestive,
                                 FeatureLineKind::Crease, FeatureLineKind::Boundary, FeatureLineKind::Silhouette})
      margin = std::max(margin, 0.5f * styleOf(scene.objects[o].lines, kind).width + 2);
  // Whether the square of `size` pixels from (x, y) meets the motion's regions.
  auto insideMotion = [&](float x, float y, float size) {
    if (blurMoments == 0) return false;
    if (motion.everywhere) return true;
    for (const auto& r : motion.regions)
      if (r[0] - margin < x + size && x < r[2] + margin && r[1] - margin < y + size && y < r[3] + margin) return true;
    return false;
  };
  std::vector<char> tileMoves(size_t(tilesX) * size_t(tilesY));
  for (int ty = 0; ty < tilesY; ++ty)
    for (int tx = 0; tx < tilesX; ++tx)
      tileMoves[size_t(ty) * size_t(tilesX) + size_t(tx)] =
          insideMotion(float((firstTileX + tx) * kTileSize), float((firstTileY + ty) * kTileSize), float(kTileSize));
  std::vector<std::vector<TileEntry>> tiles(tileMoves.size());
  for (size_t m = 0; m < moments.size(); ++m)
    for (size_t k = 0; k < drawn.size(); ++k) {
      const size_t item = slot(m, k);
      for (size_t i = 0; i < projected[item].size(); ++i) {
        const FilmSegment& f = projected[item][i];
        for (int ty = f.py0 / kTileSize - firstTileY; ty <= (f.py1 - 1) / kTileSize - firstTileY; ++ty)
          for (int tx = f.px0 / kTileSize - firstTileX; tx <= (f.px1 - 1) / kTileSize - firstTileX; ++tx) {
            const size_t tile = size_t(ty) * size_t(tilesX) + size_t(tx);
            if (tileMoves[tile] || (m == 0 && sameEveryMoment(k)))
              tiles[tile].push_back({uint32_t(m), uint32_t(item), uint32_t(i)});
          }
      }
    }

  // Tile by tile: each moment's cover of the tile (each pixel keeps its largest coverage, which
  // does not depend on the order the segments come in), blended over the pixels; under blur, the
  // mean over the moments of the pixel with that moment's line blended over it, the moments
  // summed in their order.
  const size_t channels = image.channelCount();
  const float perMoment = 1.0f / float(moments.size());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, tiles.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    std::vector<LineCover> cover(size_t(kTileSize) * size_t(kTileSize));
    std::vector<float> coverageSum(cover.size());
    std::vector<Vec3f> colorSum(cover.size());
    std::vector<LineCover> firstCover(cover.size());  // the first moment's, for the still pixels
    auto sumMoment = [&](size_t moment) {
      if (moment == 0) firstCover = cover;
      for (size_t i = 0; i < cover.size(); ++i) {
        if (cover[i].coverage > 0) coverageSum[i] += cover[i].coverage, colorSum[i] += cover[i].coverage * cover[i].color;
        cover[i] = LineCover();
      }
    };
    for (size_t tile = range.begin(); tile != range.end(); ++tile) {
      const std::vector<TileEntry>& entries = tiles[tile];
      if (entries.empty()) continue;
      const int fullX0 = (firstTileX + int(tile % size_t(tilesX))) * kTileSize;
      const int fullY0 = (firstTileY + int(tile / size_t(tilesX))) * kTileSize;
      const int tx0 = std::max(x0, fullX0), ty0 = std::max(y0, fullY0);
      const int tx1 = std::min(x1, fullX0 + kTileSize), ty1 = std::min(y1, fullY0 + kTileSize);
      std::fill(cover.begin(), cover.end(), LineCover());
      std::fill(coverageSum.begin(), coverageSum.end(), 0.0f);
      std::fill(colorSum.begin(), colorSum.end(), Vec3f(0.0f));
      std::fill(firstCover.begin(), firstCover.end(), LineCover());
      const bool averaged = tileMoves[tile];
      size_t current = entries.front().moment;
      for (const TileEntry& e : entries) {
        const size_t m = e.moment;
        if (m != current) sumMoment(current), current = m;
        const LineMoment& moment = moments[m];
        const Vec3f& eye = moment.eye;
        coverTile(projected[e.item][e.segment], tx0, ty0, tx1, ty1, cover.data(), [&](const Vec3f& p) {
          const Vec3f toPoint = p - eye;
          const float distance = length(toPoint);
          if (!(distance > 0)) return false;
          RTCRayHit rh = makeRay(eye, toPoint / distance, distance * (1.0f - moment.hiddenShare), moment.time);
          rtcIntersect1(embree.handle(), &context, &rh);
          return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID;
        });
      }
      if (averaged) sumMoment(current);
      for (int y = ty0; y < ty1; ++y)
        for (int x = tx0; x < tx1; ++x) {
          const size_t i = size_t(y - ty0) * size_t(kTileSize) + size_t(x - tx0);
          float* px = &image.pixels[(size_t(y - y0) * size_t(image.width) + size_t(x - x0)) * channels];
          // A pixel outside the motion's regions is drawn at the first moment alone, whatever its
          // tile (so that crops, whose tiles differ, draw it alike).
          const bool stillPixel = !averaged || !insideMotion(float(x), float(y), 1.0f);
          if (stillPixel) {
            const LineCover& c = averaged ? firstCover[i] : cover[i];
            if (!(c.coverage > 0)) continue;
            for (int k = 0; k < 3; ++k) px[k] = px[k] * (1 - c.coverage) + c.color[k] * c.coverage;
            px[3] = px[3] + (1 - px[3]) * c.coverage;
            continue;
          }
          const float coverage = coverageSum[i] * perMoment;
          if (!(coverage > 0)) continue;
          for (int k = 0; k < 3; ++k) px[k] = px[k] * (1 - coverage) + colorSum[i][k] * perMoment;
          px[3] = px[3] + (1 - px[3]) * coverage;
        }
    }
  });
}

}  // namespace geri::detail
