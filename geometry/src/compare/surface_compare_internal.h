// The piece of compareSurfaces() that tests check on their own: the per-vertex discrete
// curvature. (Its point–triangle distance and triangle BVH are common/point_triangle_distance.h
// and spatial/triangle_bvh.h.)
#pragma once

#include "geri/core/vec.h"

#include <cstdint>
#include <vector>

namespace geri::surface_compare_detail {

// Per-vertex discrete |κ1|+|κ2| of a triangle mesh (the curvature module's absPrincipalSum:
// angle defect and dihedral |H| over mixed Voronoi areas). Vertices without triangles get 0.
std::vector<double> vertexAbsoluteCurvatures(const std::vector<Vec3f>& positions,
                                             const std::vector<uint32_t>& triangles);

}  // namespace geri::surface_compare_detail
