// Uniform subdivision through OpenSubdiv Far (Pixar, https://graphics.pixar.com/opensubdiv):
// Catmull & Clark 1978, "Recursively generated B-spline surfaces on arbitrary topological meshes";
// Loop 1987, "Smooth subdivision surfaces based on triangles"; creases after DeRose, Kass & Truong
// 1998, "Subdivision surfaces in character animation".
//
// The mesh's own arrays are handed to Far as they are (TopologyDescriptor), primvars are refined
// straight from and into Vec3f / Vec2f arrays, and the last level is converted once at the end:
// the only copies are the ones the output needs.
#include "geri/geometry/subdivide.h"

#include "mesh/vertex_adjacency.h"
#include "subdivision/subdivide_internal.h"

#include "geri/core/error.h"
#include "geri/geometry/mesh_ops.h"

#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace geri {

namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

// Far reads face sizes and vertex indices as int; PolygonMesh stores them as uint32_t. Reading an
// object through the signed type corresponding to its own is allowed, and every index has been
// checked to be below the vertex count, which itself fits an int.
static_assert(sizeof(Far::Index) == sizeof(uint32_t) && sizeof(int) == sizeof(uint32_t));

constexpr int kMinLevels = 1, kMaxLevels = 8;

SourceLocation at(const std::string& source, std::string element) { return {source, 0, 0, std::move(element)}; }

inline void addScaled(Vec3f& d, const Vec3f& s, float w) {
  d.x += w * s.x;
  d.y += w * s.y;
  d.z += w * s.z;
}
inline void addScaled(Vec2f& d, const Vec2f& s, float w) {
  d.x += w * s.x;
  d.y += w * s.y;
}

// PrimvarRefiner works on any `buffer[i].Clear()` / `buffer[i].AddWithWeight(other[j], w)`;
// these views give it Vec3f / Vec2f arrays directly, so nothing is copied in or out.
template <class V>
struct PrimvarRef {
  V* value;
  void Clear() { *value = V{}; }
  template <class S>
  void AddWithWeight(const PrimvarRef<S>& s, float weight) { addScaled(*value, *s.value, weight); }
};

template <class V>
struct PrimvarArray {
  V* data;
  PrimvarRef<V> operator[](int i) const { return {data + i}; }
};

// A destination whose writes are dropped: Limit() always computes positions, we want tangents only.
struct DiscardRef {
  void Clear() {}
  template <class S>
  void AddWithWeight(const S&, float) {}
};
struct DiscardArray {
  DiscardRef operator[](int) const { return {}; }
};

// Refines one primvar level by level: `step(level, parentValues, childValues)` fills level
// `level` from level `level - 1`; levels 1 … n-1 go through two scratch arrays, level n goes
// straight into `last`. `count(level)` is the number of values at a level.
template <class T, class Count, class Step>
void refineLevels(int levels, const T* base, std::vector<T>& last, Count count, Step step) {
  std::vector<T> scratch[2];
  for (int level = 1; level < levels; ++level) {
    std::vector<T>& buffer = scratch[level % 2];
    if (buffer.size() < size_t(count(level))) buffer.resize(size_t(count(level)));
  }
  last.resize(size_t(count(levels)));
  const T* src = base;
  for (int level = 1; level <= levels; ++level) {
    T* dst = level == levels ? last.data() : scratch[level % 2].data();
    step(level, src, dst);
    src = dst;
  }
}

// The corners around each vertex (the shared adjacency's corner rows) with each corner's face:
// enough to walk the mesh's edges without a halfedge structure.
class CornerTable {
 public:
  explicit CornerTable(const PolygonMesh& mesh)
      : index_(mesh.faceIndices.data()), faceSize_(mesh.faceSizes.data()),
        adjacency_(detail::polygonAdjacency(mesh, detail::AdjacencyRows::Corners)) {
    const size_t corners = mesh.faceIndices.size();
    faceStart_.resize(mesh.faceSizes.size());
    faceOf_.resize(corners);
    uint32_t c = 0;
    for (uint32_t f = 0; f < uint32_t(mesh.faceSizes.size()); ++f) {
      faceStart_[f] = c;
      for (uint32_t k = 0; k < mesh.faceSizes[f]; ++k) faceOf_[c++] = f;
    }
  }

  const uint32_t* cornersBegin(uint32_t v) const { return adjacency_.cornersBegin(v); }
  const uint32_t* cornersEnd(uint32_t v) const { return adjacency_.cornersEnd(v); }
  uint32_t vertex(uint32_t c) const { return index_[c]; }
  uint32_t face(uint32_t c) const { return faceOf_[c]; }
  uint32_t next(uint32_t c) const {
    const uint32_t f = faceOf_[c];
    return c + 1 == faceStart_[f] + faceSize_[f] ? faceStart_[f] : c + 1;
  }
  uint32_t prev(uint32_t c) const {
    const uint32_t f = faceOf_[c];
    return c == faceStart_[f] ? faceStart_[f] + faceSize_[f] - 1 : c - 1;
  }
  bool hasEdge(uint32_t a, uint32_t b) const {
    for (const uint32_t* c = cornersBegin(a); c != cornersEnd(a); ++c)
      if (vertex(next(*c)) == b || vertex(prev(*c)) == b) return true;
    return false;
  }

 private:
  const uint32_t* index_;
  const uint32_t* faceSize_;
  detail::VertexAdjacency adjacency_;
  std::vector<uint32_t> faceStart_, faceOf_;
};

uint64_t edgeKey(uint32_t a, uint32_t b) {
  return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
}

// Unit normal of a polygon by Newell's method, or zero for a degenerate one.
Vec3f polygonNormal(const Vec3f* positions, const uint32_t* index, uint32_t n) {
  Vec3f sum{0.0f};
  const Vec3f& origin = positions[index[0]];
  for (uint32_t i = 1; i + 1 < n; ++i)
    sum += cross(positions[index[i]] - origin, positions[index[i + 1]] - origin);
  const float len = length(sum);
  return len > 0.0f && std::isfinite(len) ? sum / len : Vec3f{0.0f};
}

// Appends an infinitely sharp crease for every edge whose two faces' normals differ by more than
// `degrees`, unless the edge has an explicit crease (which then wins). Each edge is visited from
// its lowest-numbered halfedge; a face that runs along the edge in the same direction as the
// first one is oppositely oriented, so its normal is flipped before comparing.
void addAngleCreases(const PolygonMesh& mesh, const CornerTable& table, float degrees,
                     const std::vector<uint64_t>& explicitEdges, std::vector<Far::Index>& pairs,
                     std::vector<float>& weights) {
  std::vector<Vec3f> normals(mesh.faceCount());
  for (uint32_t f = 0, c = 0; f < uint32_t(mesh.faceCount()); c += mesh.faceSizes[f], ++f)
    normals[f] = polygonNormal(mesh.positions.data(), mesh.faceIndices.data() + c, mesh.faceSizes[f]);
  const float cosLimit = float(std::cos(double(degrees) * M_PI / 180.0));
  auto bends = [&](uint32_t f, uint32_t g, float sign) {
    const Vec3f &nf = normals[f], &ng = normals[g];
    const bool valid = dot(nf, nf) > 0.0f && dot(ng, ng) > 0.0f;
    return valid && sign * dot(nf, ng) < cosLimit;
  };
  for (uint32_t c = 0; c < uint32_t(mesh.cornerCount()); ++c) {
    const uint32_t a = table.vertex(c), b = table.vertex(table.next(c));
    if (a == b) continue;
    bool canonical = true, sharp = false;
    for (const uint32_t* d = table.cornersBegin(a); d != table.cornersEnd(a) && canonical; ++d) {
      const uint32_t along = *d, against = table.prev(*d);  // halfedges a→b and b→a, if they are
      if (table.vertex(table.next(along)) == b && along != c) {
        canonical = along > c;
        sharp = sharp || bends(table.face(c), table.face(along), -1.0f);
      }
      if (table.vertex(against) == b) {
        canonical = canonical && against > c;
        sharp = sharp || bends(table.face(c), table.face(against), 1.0f);
      }
    }
    if (!canonical || !sharp) continue;
    if (std::binary_search(explicitEdges.begin(), explicitEdges.end(), edgeKey(a, b))) continue;
    pairs.push_back(Far::Index(a));
    pairs.push_back(Far::Index(b));
    weights.push_back(Sdc::Crease::SHARPNESS_INFINITE);
  }
}

void checkSharpness(float sharpness, const SourceLocation& where) {
  if (!(sharpness >= 0.0f && sharpness <= kMaxSharpness))
    throw InputError(where, "sharpness is " + std::to_string(sharpness) +
                                "; expected 0 to 1e6 (0 smooth, 10 and above infinitely sharp)");
}

void checkVertex(uint32_t v, size_t vertexCount, const SourceLocation& where) {
  if (v >= vertexCount)
    throw InputError(where, "vertex " + std::to_string(v) + " is out of range; the mesh has " +
                                std::to_string(vertexCount) + " vertices");
}

// The checks that need no topology: levels, angles, sharpness values, vertex ranges, face sizes,
// and whether the result still fits OpenSubdiv's int indices.
void checkInput(const PolygonMesh& mesh, const SubdivideOptions& options, bool splitToTriangles,
                const std::string& source) {
  if (options.levels < kMinLevels || options.levels > kMaxLevels)
    throw InputError(at(source, "levels"), "levels is " + std::to_string(options.levels) + "; expected " +
                                               std::to_string(kMinLevels) + " to " + std::to_string(kMaxLevels));
  if (!std::isnan(options.creaseAngle) && !(options.creaseAngle >= 0.0f && options.creaseAngle <= 180.0f))
    throw InputError(at(source, "crease_angle"), "crease_angle is " + std::to_string(options.creaseAngle) +
                                                     " degrees; expected 0 to 180, or NaN for none");
  checkMeshIndices(mesh, source);
  if (mesh.faceCount() == 0) throw InputError(at(source, ""), "the mesh has no faces; subdivision needs at least one");
  for (size_t f = 0; f < mesh.faceCount(); ++f) {
    if (mesh.faceSizes[f] < 3)
      throw InputError(at(source, "face " + std::to_string(f)),
                       "face has " + std::to_string(mesh.faceSizes[f]) + " corners; subdivision needs at least 3");
    if (options.scheme == SubdivisionScheme::Loop && mesh.faceSizes[f] != 3)
      throw InputError(at(source, "face " + std::to_string(f)),
                       "Loop subdivision needs triangles, but face " + std::to_string(f) + " has " +
                           std::to_string(mesh.faceSizes[f]) + " corners; triangulate first or use catmull-clark");
  }
  if (mesh.positions.size() >= size_t(INT_MAX))
    throw InputError(at(source, ""), "the mesh has more vertices than OpenSubdiv can index");
  // Far counts face corners of all levels in an int; the levels sum to 4/3 of the last one.
  const double levelOneFaces = splitToTriangles ? 4.0 * double(mesh.faceCount()) : double(mesh.cornerCount());
  const double lastFaces = levelOneFaces * std::ldexp(1.0, 2 * (options.levels - 1));
  const double allCorners = lastFaces * (splitToTriangles ? 3.0 : 4.0) * 4.0 / 3.0 + double(mesh.cornerCount());
  if (allCorners >= double(INT_MAX))
    throw InputError(at(source, "levels"), std::to_string(options.levels) + " levels would make " +
                                               std::to_string(uint64_t(lastFaces)) +
                                               " faces, more than OpenSubdiv can index; use fewer levels");
  for (size_t i = 0; i < options.creases.size(); ++i) {
    const Crease& c = options.creases[i];
    const SourceLocation where = at(source, "creases[" + std::to_string(i) + "]");
    checkVertex(c.v0, mesh.positions.size(), where);
    checkVertex(c.v1, mesh.positions.size(), where);
    if (c.v0 == c.v1)
      throw InputError(where, "both vertices are " + std::to_string(c.v0) + "; a crease needs an edge's two vertices");
    checkSharpness(c.sharpness, where);
  }
  for (size_t i = 0; i < options.corners.size(); ++i) {
    const SourceLocation where = at(source, "corners[" + std::to_string(i) + "]");
    checkVertex(options.corners[i].vertex, mesh.positions.size(), where);
    checkSharpness(options.corners[i].sharpness, where);
  }
}

Sdc::Options::FVarLinearInterpolation fvarInterpolation(UvInterpolation uv) {
  switch (uv) {
    case UvInterpolation::None: return Sdc::Options::FVAR_LINEAR_NONE;
    case UvInterpolation::CornersOnly: return Sdc::Options::FVAR_LINEAR_CORNERS_ONLY;
    case UvInterpolation::CornersPlus1: return Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1;
    case UvInterpolation::CornersPlus2: return Sdc::Options::FVAR_LINEAR_CORNERS_PLUS2;
    case UvInterpolation::Boundaries: return Sdc::Options::FVAR_LINEAR_BOUNDARIES;
    case UvInterpolation::All: return Sdc::Options::FVAR_LINEAR_ALL;
  }
  return Sdc::Options::FVAR_LINEAR_CORNERS_PLUS1;
}

// Per-vertex unit normals of the limit surface at the last level's vertices, from the limit
// tangents (normal = du × dv). Where the tangents are degenerate, the mean of the normals of
// the vertex's faces stands in.
std::vector<Vec3f> limitNormals(const Far::TopologyRefiner& refiner, const std::vector<Vec3f>& positions) {
  const size_t n = positions.size();
  std::vector<Vec3f> du(n), dv(n);
  PrimvarArray<Vec3f> duArray{du.data()}, dvArray{dv.data()};
  DiscardArray limitPositions;
  Far::PrimvarRefiner(refiner).Limit(PrimvarArray<const Vec3f>{positions.data()}, limitPositions, duArray, dvArray);
  const Far::TopologyLevel& last = refiner.GetLevel(refiner.GetMaxLevel());
  for (size_t v = 0; v < n; ++v) {
    Vec3f normal = cross(du[v], dv[v]);
    float len = length(normal);
    if (!(len > 1e-12f * length(du[v]) * length(dv[v])) || !std::isfinite(len)) {
      normal = Vec3f{0.0f};
      for (Far::Index f : last.GetVertexFaces(Far::Index(v))) {
        const Far::ConstIndexArray fv = last.GetFaceVertices(f);
        normal += polygonNormal(positions.data(), reinterpret_cast<const uint32_t*>(&fv[0]), uint32_t(fv.size()));
      }
      len = length(normal);
      if (!(len > 0.0f)) {
        normal = Vec3f{0, 0, 1};
        len = 1.0f;
      }
    }
    du[v] = normal / len;
  }
  return du;
}

}  // namespace

namespace {

// The face count `levels` uniform steps make, known before any work: one step turns an n-gon into
// n quads (Catmull-Clark, bilinear on polygons) or a triangle into 4 (Loop, Butterfly, bilinear on
// triangles); later steps multiply by 4. Refused past kMaxSubdividedFaces, where the result would
// take gigabytes (about 200 bytes a face through the pipeline and the renderer).
void checkOutputSize(const PolygonMesh& mesh, const SubdivideOptions& options, const std::string& source) {
  const bool allTriangles =
      std::all_of(mesh.faceSizes.begin(), mesh.faceSizes.end(), [](uint32_t n) { return n == 3; });
  const bool triangleSplit = options.scheme == SubdivisionScheme::Loop || options.scheme == SubdivisionScheme::Butterfly ||
                             (options.scheme == SubdivisionScheme::Bilinear && allTriangles);
  double faces = 0;
  for (uint32_t n : mesh.faceSizes) faces += triangleSplit ? 4.0 : double(n);
  faces *= std::pow(4.0, std::max(0, options.levels - 1));
  if (faces > double(kMaxSubdividedFaces)) {
    char estimate[64];
    std::snprintf(estimate, sizeof estimate, "%.3g", faces);
    throw InputError(at(source, "levels"), std::to_string(options.levels) + " levels of subdivision would make about " +
                                               estimate + " faces from " + std::to_string(mesh.faceCount()) +
                                               "; at most " + std::to_string(kMaxSubdividedFaces) +
                                               " are allowed (use fewer levels, or simplify first)");
  }
}

}  // namespace

PolygonMesh subdivide(const PolygonMesh& mesh, const SubdivideOptions& options, const std::string& source) {
  checkOutputSize(mesh, options, source);
  if (options.scheme == SubdivisionScheme::Butterfly) return subdivideButterfly(mesh, options, source);

  // Far's bilinear scheme splits every face into quads; a triangle mesh stays a triangle mesh by
  // using Loop's triangle split with midpoint weights instead (the same piecewise-linear surface).
  const bool allTriangles =
      std::all_of(mesh.faceSizes.begin(), mesh.faceSizes.end(), [](uint32_t n) { return n == 3; });
  const bool linearTriangles = options.scheme == SubdivisionScheme::Bilinear && allTriangles;
  const bool splitToTriangles = options.scheme == SubdivisionScheme::Loop || linearTriangles;
  checkInput(mesh, options, splitToTriangles, source);

  // Creases: the explicit ones, then infinitely sharp ones where faces meet at more than creaseAngle.
  std::vector<Far::Index> creasePairs;
  std::vector<float> creaseWeights;
  const bool angleCreases = !std::isnan(options.creaseAngle) && options.scheme != SubdivisionScheme::Bilinear;
  if (!options.creases.empty() || angleCreases) {
    const CornerTable table(mesh);
    std::vector<uint64_t> explicitEdges;
    for (size_t i = 0; i < options.creases.size(); ++i) {
      const Crease& c = options.creases[i];
      if (!table.hasEdge(c.v0, c.v1))
        throw InputError(at(source, "creases[" + std::to_string(i) + "]"),
                         "vertices " + std::to_string(c.v0) + " and " + std::to_string(c.v1) +
                             " are not joined by an edge of the mesh; a crease must name an existing edge");
      creasePairs.push_back(Far::Index(c.v0));
      creasePairs.push_back(Far::Index(c.v1));
      creaseWeights.push_back(c.sharpness);
      explicitEdges.push_back(edgeKey(c.v0, c.v1));
    }
    if (angleCreases) {
      std::sort(explicitEdges.begin(), explicitEdges.end());
      addAngleCreases(mesh, table, options.creaseAngle, explicitEdges, creasePairs, creaseWeights);
    }
  }
  std::vector<Far::Index> cornerVertices;
  std::vector<float> cornerWeights;
  for (const CornerSharpness& c : options.corners) {
    cornerVertices.push_back(Far::Index(c.vertex));
    cornerWeights.push_back(c.sharpness);
  }

  Far::TopologyDescriptor desc;
  desc.numVertices = int(mesh.positions.size());
  desc.numFaces = int(mesh.faceCount());
  desc.numVertsPerFace = reinterpret_cast<const int*>(mesh.faceSizes.data());
  desc.vertIndicesPerFace = reinterpret_cast<const Far::Index*>(mesh.faceIndices.data());
  desc.numCreases = int(creaseWeights.size());
  desc.creaseVertexIndexPairs = creasePairs.data();
  desc.creaseWeights = creaseWeights.data();
  desc.numCorners = int(cornerWeights.size());
  desc.cornerVertexIndices = cornerVertices.data();
  desc.cornerWeights = cornerWeights.data();
  // UVs are face-varying either way: per-vertex UVs are indexed like the positions.
  const bool hasUvs = !mesh.uvs.empty();
  Far::TopologyDescriptor::FVarChannel uvChannel;
  if (hasUvs) {
    uvChannel.numValues = int(mesh.uvs.values.size());
    uvChannel.valueIndices = reinterpret_cast<const Far::Index*>(mesh.uvs.perCorner() ? mesh.uvs.indices.data()
                                                                                       : mesh.faceIndices.data());
    desc.numFVarChannels = 1;
    desc.fvarChannels = &uvChannel;
  }
  // Vertex colours per vertex are refined like the positions (a vertex primvar); per-corner ones
  // (colour seams) are a face-varying channel after the UVs'.
  const bool hasColors = !mesh.colors.empty(), colorsPerCorner = mesh.colors.perCorner();
  Far::TopologyDescriptor::FVarChannel fvarChannels[2];
  const int colorChannel = hasUvs ? 1 : 0;
  if (colorsPerCorner) {
    if (hasUvs) fvarChannels[0] = uvChannel;
    fvarChannels[colorChannel].numValues = int(mesh.colors.values.size());
    fvarChannels[colorChannel].valueIndices = reinterpret_cast<const Far::Index*>(mesh.colors.indices.data());
    desc.numFVarChannels = colorChannel + 1;
    desc.fvarChannels = fvarChannels;
  }

  Sdc::Options sdcOptions;
  sdcOptions.SetVtxBoundaryInterpolation(options.boundary == BoundaryInterpolation::EdgeOnly
                                             ? Sdc::Options::VTX_BOUNDARY_EDGE_ONLY
                                             : Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  sdcOptions.SetFVarLinearInterpolation(linearTriangles ? Sdc::Options::FVAR_LINEAR_ALL
                                                        : fvarInterpolation(options.uvInterpolation));
  const Sdc::SchemeType scheme = options.scheme == SubdivisionScheme::CatmullClark ? Sdc::SCHEME_CATMARK
                                 : splitToTriangles                                 ? Sdc::SCHEME_LOOP
                                                                                    : Sdc::SCHEME_BILINEAR;
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(scheme, sdcOptions)));
  if (!refiner) throw InputError(at(source, ""), "OpenSubdiv could not build the mesh's topology");

  const bool wantLimitNormals = options.limitNormals && options.scheme != SubdivisionScheme::Bilinear;
  Far::TopologyRefiner::UniformOptions uniform(options.levels);
  uniform.fullTopologyInLastLevel = wantLimitNormals;  // Limit() walks the last level's neighbourhoods
  refiner->RefineUniform(uniform);

  const int levels = options.levels;
  const Far::PrimvarRefiner primvar(*refiner);
  PolygonMesh out;
  auto vertexCount = [&](int level) { return refiner->GetLevel(level).GetNumVertices(); };
  // Positions, and per-vertex colours, as vertex primvars.
  const auto refineVertexValues = [&](const Vec3f* values, std::vector<Vec3f>& refined) {
    if (linearTriangles) {
      // Child vertices of vertices keep their place, child vertices of edges sit at the midpoints.
      refineLevels(levels, values, refined, vertexCount, [&](int level, const Vec3f* src, Vec3f* dst) {
        const Far::TopologyLevel& parent = refiner->GetLevel(level - 1);
        for (Far::Index v = 0; v < parent.GetNumVertices(); ++v) dst[parent.GetVertexChildVertex(v)] = src[v];
        for (Far::Index e = 0; e < parent.GetNumEdges(); ++e) {
          const Far::ConstIndexArray ev = parent.GetEdgeVertices(e);
          dst[parent.GetEdgeChildVertex(e)] = 0.5f * (src[ev[0]] + src[ev[1]]);
        }
      });
    } else {
      refineLevels(levels, values, refined, vertexCount, [&](int level, const Vec3f* src, Vec3f* dst) {
        PrimvarArray<Vec3f> dstArray{dst};
        primvar.Interpolate(level, PrimvarArray<const Vec3f>{src}, dstArray);
      });
    }
  };
  refineVertexValues(mesh.positions.data(), out.positions);
  if (hasColors && !colorsPerCorner) refineVertexValues(mesh.colors.values.data(), out.colors.values);

  const Far::TopologyLevel& last = refiner->GetLevel(levels);
  const int faceCount = last.GetNumFaces();
  out.faceSizes.resize(size_t(faceCount));
  out.faceIndices.resize(size_t(last.GetNumFaceVertices()));
  {
    uint32_t* sizes = out.faceSizes.data();
    uint32_t* corner = out.faceIndices.data();
    for (Far::Index f = 0; f < faceCount; ++f) {
      const Far::ConstIndexArray fv = last.GetFaceVertices(f);
      sizes[f] = uint32_t(fv.size());
      for (int k = 0; k < fv.size(); ++k) *corner++ = uint32_t(fv[k]);
    }
  }

  if (hasUvs) {
    refineLevels(levels, mesh.uvs.values.data(), out.uvs.values,
                 [&](int level) { return refiner->GetLevel(level).GetNumFVarValues(0); },
                 [&](int level, const Vec2f* src, Vec2f* dst) {
                   PrimvarArray<Vec2f> dstArray{dst};
                   primvar.InterpolateFaceVarying(level, PrimvarArray<const Vec2f>{src}, dstArray, 0);
                 });
    out.uvs.indices.resize(out.faceIndices.size());
    uint32_t* corner = out.uvs.indices.data();
    for (Far::Index f = 0; f < faceCount; ++f)
      for (Far::Index value : last.GetFaceFVarValues(f, 0)) *corner++ = uint32_t(value);
  }
  if (colorsPerCorner) {
    refineLevels(levels, mesh.colors.values.data(), out.colors.values,
                 [&](int level) { return refiner->GetLevel(level).GetNumFVarValues(colorChannel); },
                 [&](int level, const Vec3f* src, Vec3f* dst) {
                   PrimvarArray<Vec3f> dstArray{dst};
                   primvar.InterpolateFaceVarying(level, PrimvarArray<const Vec3f>{src}, dstArray, colorChannel);
                 });
    out.colors.indices.resize(out.faceIndices.size());
    uint32_t* corner = out.colors.indices.data();
    for (Far::Index f = 0; f < faceCount; ++f)
      for (Far::Index value : last.GetFaceFVarValues(f, colorChannel)) *corner++ = uint32_t(value);
  }

  if (!mesh.faceMaterials.empty()) {
    refineLevels(levels, mesh.faceMaterials.data(), out.faceMaterials,
                 [&](int level) { return refiner->GetLevel(level).GetNumFaces(); },
                 [&](int level, const int32_t* src, int32_t* dst) {
                   const Far::TopologyLevel& child = refiner->GetLevel(level);
                   for (Far::Index f = 0; f < child.GetNumFaces(); ++f) dst[f] = src[child.GetFaceParentFace(f)];
                 });
  }
  out.materials = mesh.materials;

  if (wantLimitNormals) out.normals.values = limitNormals(*refiner, out.positions);
  return out;
}

}  // namespace geri
