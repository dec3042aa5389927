// Bicubic tensor-product patches (Bézier or uniform B-spline), tessellated into a mesh with
// exact normals. A patch is P(u, v) = T(v)ᵀ M G Mᵀ T(u), with G its 4 × 4 grid of control
// points (rows along u), M the basis matrix and T(t) = (1, t, t², t³); a B-spline patch is
// brought to its Bézier form first, so one evaluation serves both.
#pragma once

#include "geri/geometry/mesh.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace geri {

enum class PatchBasis { Bezier, BSpline };

// A set of patches over shared control points. Patch k's control point 4·row + column is
// points[patches[k][4·row + column]]; u runs along a row (the column index), v across rows, and
// ∂P/∂u × ∂P/∂v is the outward normal, so a patch's rows go counter-clockwise seen from outside
// when read along u. Neighbouring Bézier patches join where they share a boundary row or column
// of control points; B-spline patches join where they share three.
struct PatchSet {
  PatchBasis basis = PatchBasis::Bezier;
  std::vector<Vec3f> points;
  std::vector<std::array<uint32_t, 16>> patches;
};

// How finely to tessellate: `rate` segments along each side of every patch, or segments no longer
// than about `edgeLength` (object units, measured on the control polygons; each boundary's rate
// depends only on that boundary, so neighbours agree and interiors are stitched to their sides).
// Exactly one of the two is set (rate > 0 or edgeLength > 0).
struct PatchTessellation {
  int rate = 0;
  double edgeLength = 0;
};

// The most segments along one side of a patch.
inline constexpr int kMaxPatchRate = 1024;

// The patches as one mesh: vertices on shared boundaries are shared (boundaries are evaluated
// once, as curves, so they meet bit for bit: no cracks), boundaries collapsed to a point (the
// poles of the classic teapot) become one vertex and the faces they would flatten are left out.
// Per-corner normals are each patch's exact ∂P/∂u × ∂P/∂v, normalised; where that vanishes (a
// degenerate corner) the normal is taken just inside the patch. Per-corner UVs are the patch
// parameters. Regular patches give quads, stitched ones triangles along their sides.
// `facePatch`, when given, receives each face's patch index. Throws InputError naming `source`
// and the patch for an index out of range, non-finite points, or more faces than
// kMaxSubdividedFaces (estimated before any work).
PolygonMesh tessellatePatches(const PatchSet& set, const PatchTessellation& tessellation, const std::string& source,
                              std::vector<uint32_t>* facePatch = nullptr);

}  // namespace geri
