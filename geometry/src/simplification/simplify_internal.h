// Declarations private to the geometry library, exposed for tests of simplify.cpp.
#pragma once

#include "geri/geometry/simplify.h"

#include <cstdint>

namespace geri {

// The discrete curvature |κ1| + |κ2| at `vertex` of a triangle mesh, as the DDEM of
// Kim, Kim & Lee (2002) uses it: from the angle defect (integral Gaussian curvature) and
// ¼ Σ ‖e‖·|β| (integral absolute mean curvature), each divided by the mixed Voronoi area, through
// the curvature module's fanAbsolutePrincipalCurvatureSum().
double discreteCurvature(const PolygonMesh& triangles, uint32_t vertex);

}  // namespace geri
