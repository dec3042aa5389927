#include "geri/scene/geometry_ops.h"

#include "geometry_ops_internal.h"
#include "height_field.h"

#include <filesystem>

namespace geri {

namespace {

using Kind = GeometryOpParameter::Kind;

const std::vector<std::string> kSchemes{"catmull-clark", "loop", "bilinear", "butterfly"};
const std::vector<std::string> kBoundaries{"edge-only", "edge-and-corner"};
const std::vector<std::string> kUvModes{"none", "corners-only", "corners-plus1", "corners-plus2", "boundaries", "all"};

std::vector<std::string> keysOf(const GeometryOpSpec& spec) {
  std::vector<std::string> keys{"op"};
  for (const GeometryOpParameter& p : spec.parameters) keys.push_back(p.key);
  return keys;
}

const GeometryOpSpec& specOf(const std::string& op) {
  for (const GeometryOpSpec& s : geometryOpSpecs())
    if (s.op == op) return s;
  throw std::logic_error("no spec for op " + op);
}

SubdivideOp readSubdivide(const detail::Node& node) {
  detail::ObjectReader o(node, keysOf(specOf("subdivide")));
  o.finish();
  SubdivideOp op;
  SubdivideOptions& s = op.options;
  if (auto v = o.optional("scheme")) {
    const std::string scheme = v->choice(kSchemes, "scheme");
    s.scheme = scheme == "catmull-clark" ? SubdivisionScheme::CatmullClark
               : scheme == "loop"        ? SubdivisionScheme::Loop
               : scheme == "bilinear"    ? SubdivisionScheme::Bilinear
                                         : SubdivisionScheme::Butterfly;
  }
  if (auto v = o.optional("levels")) s.levels = int(v->integer(1, 8));
  if (auto v = o.optional("creases")) {
    v->expectArray();
    for (size_t i = 0; i < v->size(); ++i) {
      const detail::Node c = v->element(i);
      c.expectArray();
      if (c.size() != 3) c.fail("expected [vertex, vertex, sharpness]");
      const uint32_t a = uint32_t(c.element(0).integer(0, 0xFFFFFFFEll));
      const uint32_t b = uint32_t(c.element(1).integer(0, 0xFFFFFFFEll));
      if (a == b) c.fail("a crease needs two different vertices");
      s.creases.push_back({a, b, float(c.element(2).number(0, 1e6))});
    }
  }
  if (auto v = o.optional("corners")) {
    v->expectArray();
    for (size_t i = 0; i < v->size(); ++i) {
      const detail::Node c = v->element(i);
      c.expectArray();
      if (c.size() != 2) c.fail("expected [vertex, sharpness]");
      s.corners.push_back({uint32_t(c.element(0).integer(0, 0xFFFFFFFEll)), float(c.element(1).number(0, 1e6))});
    }
  }
  if (auto v = o.optional("crease_angle")) s.creaseAngle = float(v->number(0, 180));
  if (auto v = o.optional("boundary"))
    s.boundary = v->choice(kBoundaries, "boundary interpolation") == "edge-only" ? BoundaryInterpolation::EdgeOnly
                                                                                  : BoundaryInterpolation::EdgeAndCorner;
  if (auto v = o.optional("uv_interpolation")) {
    const std::string m = v->choice(kUvModes, "UV interpolation");
    s.uvInterpolation = UvInterpolation(std::find(kUvModes.begin(), kUvModes.end(), m) - kUvModes.begin());
  }
  if (auto v = o.optional("limit_normals")) s.limitNormals = v->boolean();
  const bool approximating = s.scheme == SubdivisionScheme::CatmullClark || s.scheme == SubdivisionScheme::Loop;
  if (s.limitNormals && !approximating)
    node.member("limit_normals").fail("limit normals exist for catmull-clark and loop only");
  if (s.scheme == SubdivisionScheme::Butterfly && (!s.creases.empty() || !s.corners.empty() || !std::isnan(s.creaseAngle)))
    node.fail("butterfly subdivision takes no creases, corners or crease_angle");
  return op;
}

SimplifyOp readSimplify(const detail::Node& node) {
  detail::ObjectReader o(node, keysOf(specOf("simplify")));
  o.finish();
  SimplifyOp op;
  SimplifyOptions& s = op.options;
  if (auto v = o.optional("method"))
    s.method = v->choice({"qem", "ddem"}, "simplification method") == "qem" ? SimplifyMethod::Qem : SimplifyMethod::Ddem;
  int targets = 0;
  if (auto v = o.optional("target_faces")) {
    s.targetFaces = size_t(v->integer(1, int64_t(1) << 40));
    ++targets;
  }
  if (auto v = o.optional("ratio")) {
    s.ratio = v->number(0, 1);
    if (!(s.ratio > 0 && s.ratio < 1)) v->fail("ratio must lie strictly between 0 and 1");
    ++targets;
  }
  if (auto v = o.optional("max_error")) {
    s.maxError = v->number(0, 1e30);
    ++targets;
  }
  if (targets != 1) node.fail("simplify needs exactly one of \"target_faces\", \"ratio\" or \"max_error\"");
  if (auto v = o.optional("tangent_weight")) s.tangentWeight = v->number(0, 1e9);
  if (auto v = o.optional("curvature_weight")) s.curvatureWeight = v->number(0, 1e9);
  if (auto v = o.optional("min_triangle_quality")) s.minTriangleQuality = v->number(0, 1);
  return op;
}

CurvatureOp readCurvature(const detail::Node& node) {
  detail::ObjectReader o(node, keysOf(specOf("curvature")));
  o.finish();
  CurvatureOp op;
  CurvatureOptions& c = op.options;
  if (auto v = o.optional("method"))
    c.method = v->choice({"fit", "tensor"}, "curvature method") == "fit" ? PrincipalCurvatureMethod::Fit
                                                                         : PrincipalCurvatureMethod::Tensor;
  if (auto v = o.optional("rings")) c.rings = int(v->integer(1, 2));
  if (auto v = o.optional("affine")) c.affine = v->boolean();
  if (auto v = o.optional("smoothing")) c.smoothingIterations = int(v->integer(0, 100));
  return op;
}

DisplaceOp readDisplace(const detail::Node& node) {
  detail::ObjectReader o(node, keysOf(specOf("displace")));
  o.finish();
  DisplaceOp op;
  DisplaceOptions& d = op.options;
  const detail::Node texture = o.get("texture");
  // Relative to the file the op was read from (the scene), else to the working directory.
  std::filesystem::path path = texture.nonEmptyString();
  if (path.is_relative() && !node.file().empty())
    path = std::filesystem::path(node.file()).parent_path() / path;
  d.texturePath = path.lexically_normal().string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(d.texturePath, ec))
    texture.fail("displacement texture \"" + d.texturePath + "\" does not exist or is not a file");
  d.texture = detail::readHeightField(d.texturePath, texture.location());
  if (auto v = o.optional("scale")) d.scale = float(v->number(-1e6, 1e6));
  if (auto v = o.optional("offset")) d.offset = float(v->number(-1e6, 1e6));
  if (auto v = o.optional("edge_length")) {
    d.edgeLength = float(v->number());
    if (!(d.edgeLength > 0)) v->fail("expected a length > 0 (object units), or leave it out for no refinement");
  }
  if (auto v = o.optional("edge_pixels")) {
    if (d.edgeLength > 0) v->fail("give \"edge_length\" or \"edge_pixels\", not both");
    d.edgePixels = float(v->number());
    if (!(d.edgePixels > 0)) v->fail("expected a number of pixels > 0");
  }
  return op;
}

ReconstructOp readReconstruct(const detail::Node& node) {
  detail::ObjectReader o(node, keysOf(specOf("reconstruct")));
  o.finish();
  ReconstructOp op;
  ReconstructOptions& r = op.options;
  if (auto v = o.optional("scheme"))
    r.scheme = v->choice({"catmull-clark", "loop"}, "scheme") == "loop" ? SubdivisionScheme::Loop
                                                                        : SubdivisionScheme::CatmullClark;
  if (auto v = o.optional("levels")) r.levels = int(v->integer(1, 8));
  if (auto v = o.optional("resolution")) {
    if (r.levels > 0) v->fail("give \"levels\" or \"resolution\", not both");
    r.resolution = v->number();
    if (!(r.resolution > 0)) v->fail("expected a length > 0 (object units), or leave it out to follow the point spacing");
  }
  if (auto v = o.optional("mu")) {
    r.mu = v->number(0, 1);
    if (!(r.mu > 0)) v->fail("mu must be > 0: without attraction nothing moves onto the cloud");
  }
  if (auto v = o.optional("lambda")) r.lambda = v->number(0, 1);
  if (auto v = o.optional("tolerance")) {
    r.tolerance = v->number(0, 1);
    if (!(r.tolerance > 0)) v->fail("tolerance must be > 0");
  }
  if (auto v = o.optional("max_iterations")) r.maxIterations = int(v->integer(1, 100000));
  if (auto v = o.optional("target_faces")) r.targetFaces = size_t(v->integer(0, int64_t(1) << 40));
  if (auto v = o.optional("keep_outliers")) r.removeOutliers = !v->boolean();
  return op;
}

}  // namespace

const std::vector<GeometryOpSpec>& geometryOpSpecs() {
  static const std::vector<GeometryOpSpec> specs{
      {"subdivide",
       "uniform subdivision",
       {{"scheme", Kind::String, "catmull-clark (default), loop, bilinear or butterfly"},
        {"levels", Kind::Integer, "refinement levels, 1..8 (default 1)"},
        {"creases", Kind::Array, "[[v0, v1, sharpness], ...]: edge creases (sharpness 10 or more: infinitely sharp)"},
        {"corners", Kind::Array, "[[v, sharpness], ...]: sharp corner vertices"},
        {"crease_angle", Kind::Number, "degrees: edges with a larger dihedral angle become sharp"},
        {"boundary", Kind::String, "edge-and-corner (default) or edge-only"},
        {"uv_interpolation", Kind::String, "none, corners-only, corners-plus1 (default), corners-plus2, boundaries, all"},
        {"limit_normals", Kind::Boolean, "shade with the limit surface's normals (catmull-clark, loop)"}}},
      {"simplify",
       "edge-collapse simplification",
       {{"method", Kind::String, "qem (default: Garland-Heckbert quadrics) or ddem (curvature-aware)"},
        {"target_faces", Kind::Integer, "stop at this many faces"},
        {"ratio", Kind::Number, "stop at this fraction of the faces, 0 < ratio < 1"},
        {"max_error", Kind::Number, "stop before a collapse would cost more (relative to the bounding-box diagonal)"},
        {"tangent_weight", Kind::Number, "ddem: weight of the normal term T (default 1)"},
        {"curvature_weight", Kind::Number, "ddem: weight of the curvature term C (default 0: off)"},
        {"min_triangle_quality", Kind::Number, "refuse collapses leaving triangles below this quality (default 0.05)"}}},
      {"curvature",
       "per-vertex curvature attributes (mean_curvature, gaussian_curvature, k1, k2, dir1, dir2, ...)",
       {{"method", Kind::String, "principal curvatures: fit (default: least-squares fit) or tensor (Rusinkiewicz)"},
        {"rings", Kind::Integer, "fit neighbourhood, 1 or 2 rings (default 2)"},
        {"affine", Kind::Boolean, "also the affine normal and affine curvatures (default false)"},
        {"smoothing", Kind::Integer, "rounds of one-ring averaging of the scalar fields (default 0)"}}},
      {"displace",
       "displacement along the vertex normals by a height texture",
       {{"texture", Kind::String, "image file whose first channel is the height (read as data, repeating)"},
        {"scale", Kind::Number, "object units per unit of texture value (default 1)"},
        {"offset", Kind::Number, "added to the scaled height (default 0)"},
        {"edge_length", Kind::Number, "refine until no displaced edge is longer (object units; default: no refinement)"},
        {"edge_pixels", Kind::Number, "in a scene: refine until no displaced edge spans more pixels at the camera"}}},
      {"reconstruct",
       "a closed surface from a point cloud by shrink wrapping a subdivided bounding cube",
       {{"scheme", Kind::String, "loop (default) or catmull-clark: how the cube is subdivided"},
        {"levels", Kind::Integer, "subdivision levels of the cube, 1..8 (default: from resolution)"},
        {"resolution", Kind::Number, "mean edge length aimed at (object units; default 2 x the mean point spacing)"},
        {"mu", Kind::Number, "attraction to the nearest point per iteration, 0 < mu <= 1 (default 0.5)"},
        {"lambda", Kind::Number, "tangential relaxation per iteration, 0..1 (default 0.3)"},
        {"tolerance", Kind::Number, "settled when the RMS move falls below this x the bounding-box diagonal (default 1e-4)"},
        {"max_iterations", Kind::Integer, "iterations per subdivision level at most (default 200)"},
        {"target_faces", Kind::Integer, "simplify the result to this many faces (default 0: no simplification)"},
        {"keep_outliers", Kind::Boolean, "wrap every point: do not drop isolated ones first (default false)"}}},
  };
  return specs;
}

namespace detail {

GeometryOp readGeometryOp(const Node& node) {
  node.expectObject();
  if (!node.value().contains("op")) node.fail("missing required key \"op\"");
  std::vector<std::string> ops;
  for (const GeometryOpSpec& s : geometryOpSpecs()) ops.push_back(s.op);
  const std::string op = node.member("op").choice(ops, "geometry op");
  // One branch per op in geometryOpSpecs().
  if (op == "simplify") return readSimplify(node);
  if (op == "curvature") return readCurvature(node);
  if (op == "displace") return readDisplace(node);
  if (op == "reconstruct") return readReconstruct(node);
  return readSubdivide(node);
}

}  // namespace detail

GeometryOp parseGeometryOpOptions(const std::string& jsonText, const std::string& origin) {
  const detail::JsonDocument doc = detail::parseJsonDocument(jsonText, origin);
  try {
    return detail::readGeometryOp(detail::Node(doc, origin, doc.root, ""));
  } catch (const InputError& e) {
    // The JSON was made from options: name the option, not a line of text nobody wrote.
    SourceLocation where{origin, 0, 0, ""};
    std::string key = e.where().element;
    for (char& c : key)
      if (c == '_') c = '-';
    if (!key.empty()) where.element = "--" + key.substr(0, key.find_first_of(".["));
    throw InputError(where, e.problem());
  }
}

}  // namespace geri
