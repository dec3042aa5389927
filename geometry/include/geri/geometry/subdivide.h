// Subdivision surfaces: Catmull-Clark, Loop and bilinear through OpenSubdiv Far, and the
// modified Butterfly scheme of our own.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/op_options.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace geri {

enum class SubdivisionScheme { CatmullClark, Loop, Bilinear, Butterfly };

// How boundary edges and corners are treated (OpenSubdiv's Sdc::Options::VtxBoundaryInterpolation).
enum class BoundaryInterpolation { EdgeOnly, EdgeAndCorner };

// How face-varying data (UVs) is interpolated (OpenSubdiv's FVarLinearInterpolation), named as
// the scene file names them: "none" (smooth everywhere), "corners-only", "corners-plus1",
// "corners-plus2", "boundaries", "all" (linear everywhere).
enum class UvInterpolation { None, CornersOnly, CornersPlus1, CornersPlus2, Boundaries, All };

struct Crease {
  uint32_t v0, v1;   // the edge's two vertex indices
  float sharpness;   // 0 smooth … 10 and above infinitely sharp; fractional: semi-sharp
};

struct CornerSharpness {
  uint32_t vertex;
  float sharpness;
};

struct SubdivideOptions {
  SubdivisionScheme scheme = SubdivisionScheme::CatmullClark;
  int levels = 1;                                  // uniform refinement levels
  std::vector<Crease> creases;                     // edges must exist in the mesh
  std::vector<CornerSharpness> corners;
  float creaseAngle = NAN;                         // degrees: edges whose faces meet at a larger
                                                   // dihedral angle become infinitely sharp; NaN: off
  BoundaryInterpolation boundary = BoundaryInterpolation::EdgeAndCorner;
  UvInterpolation uvInterpolation = UvInterpolation::CornersPlus1;
  bool limitNormals = false;  // per-vertex normals of the limit surface (not for bilinear/butterfly)
};

// The largest crease or corner sharpness accepted (10 and above are all infinitely sharp).
constexpr float kMaxSharpness = 1e6f;

// The options' one declaration (op_options.h); subdivide() accepts exactly these ranges. For
// creases and corners the range is that of each sharpness.
template <class Options, class Visit>
std::enable_if_t<std::is_same_v<std::remove_const_t<Options>, SubdivideOptions>> forEachOption(Options& o, Visit&& visit) {
  static const OpOption scheme =
      OpOption("scheme",
               "Catmull-Clark (any polygons → quads), Loop (triangles), bilinear (any; triangle meshes stay "
               "triangles) through OpenSubdiv; modified Butterfly (triangles, interpolating: original vertices stay "
               "where they are; Zorin, Schröder & Sweldens 1996)")
          .oneOf({{"catmull-clark", int(SubdivisionScheme::CatmullClark)},
                  {"loop", int(SubdivisionScheme::Loop)},
                  {"bilinear", int(SubdivisionScheme::Bilinear)},
                  {"butterfly", int(SubdivisionScheme::Butterfly)}});
  static const OpOption levels = OpOption("levels", "uniform refinement levels").between(1, 8);
  static const OpOption creases =
      OpOption("creases",
               "edge creases by their two vertex indices (as in the file, after load-time repairs); sharpness 10 or "
               "more is infinitely sharp, fractions are semi-sharp")
          .between(0, kMaxSharpness)
          .typeText("`[[v0, v1, sharpness], ...]`")
          .unsetMeans("none");
  static const OpOption corners = OpOption("corners", "sharp corner vertices")
                                      .between(0, kMaxSharpness)
                                      .typeText("`[[v, sharpness], ...]`")
                                      .unsetMeans("none");
  static const OpOption creaseAngle =
      OpOption("crease_angle", "edges whose two faces meet at a larger angle become infinitely sharp")
          .between(0, 180)
          .typeText("degrees 0 to 180")
          .unsetMeans("off");
  static const OpOption boundary =
      OpOption("boundary", "boundary interpolation (OpenSubdiv's `VtxBoundaryInterpolation`)")
          .oneOf({{"edge-only", int(BoundaryInterpolation::EdgeOnly)},
                  {"edge-and-corner", int(BoundaryInterpolation::EdgeAndCorner)}},
                 "boundary interpolation");
  static const OpOption uvInterpolation =
      OpOption("uv_interpolation",
               "how UVs (face-varying, so seams stay seams) are interpolated (OpenSubdiv's `FVarLinearInterpolation`)")
          .oneOf({{"none", int(UvInterpolation::None)},
                  {"corners-only", int(UvInterpolation::CornersOnly)},
                  {"corners-plus1", int(UvInterpolation::CornersPlus1)},
                  {"corners-plus2", int(UvInterpolation::CornersPlus2)},
                  {"boundaries", int(UvInterpolation::Boundaries)},
                  {"all", int(UvInterpolation::All)}},
                 "UV interpolation");
  static const OpOption limitNormals =
      OpOption("limit_normals",
               "shade with the limit surface's exact normals (catmull-clark and loop) instead of normals computed "
               "from the refined faces");
  visit(scheme, o.scheme);
  visit(levels, o.levels);
  visit(creases, o.creases);
  visit(corners, o.corners);
  visit(creaseAngle, o.creaseAngle);
  visit(boundary, o.boundary);
  visit(uvInterpolation, o.uvInterpolation);
  visit(limitNormals, o.limitNormals);
}

// The most faces a subdivision may produce (about 6 GiB through the pipeline and the renderer).
constexpr size_t kMaxSubdividedFaces = size_t(1) << 25;

// Subdivides `mesh` uniformly. Loop and Butterfly need triangles (InputError otherwise);
// Catmull-Clark and bilinear take any polygons. UVs follow as face-varying data, so seams stay
// seams; per-vertex normals are dropped (recomputed downstream) unless limitNormals gives
// exact ones. Face materials follow their faces. Throws InputError naming `source` for a
// crease on an edge the mesh does not have, an out-of-range vertex, levels out of range, or a
// result of more than kMaxSubdividedFaces faces (checked before any work).
PolygonMesh subdivide(const PolygonMesh& mesh, const SubdivideOptions& options, const std::string& source);

}  // namespace geri
