// Subdivision surfaces: Catmull-Clark, Loop and bilinear through OpenSubdiv Far, and the
// modified Butterfly scheme of our own.
#pragma once

#include "geri/geometry/mesh.h"

#include <cmath>
#include <cstdint>
#include <string>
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
  int levels = 1;                                  // uniform refinement levels, 1..8
  std::vector<Crease> creases;                     // edges must exist in the mesh
  std::vector<CornerSharpness> corners;
  float creaseAngle = NAN;                         // degrees: edges whose faces meet at a larger
                                                   // dihedral angle become infinitely sharp; NaN: off
  BoundaryInterpolation boundary = BoundaryInterpolation::EdgeAndCorner;
  UvInterpolation uvInterpolation = UvInterpolation::CornersPlus1;
  bool limitNormals = false;  // per-vertex normals of the limit surface (not for bilinear/butterfly)
};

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
