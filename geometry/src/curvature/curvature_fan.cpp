// |κ1| + |κ2| of one vertex from its fan alone, for callers that evaluate neighbourhoods that
// do not exist yet (simplification's candidate collapses): the same discrete integrals and
// mixed Voronoi area as estimateCurvature().
#include "geri/geometry/curvature.h"

#include "curvature/curvature_internal.h"

#include <vector>

namespace geri {

using curvature_detail::Vec3d;

double fanAbsolutePrincipalCurvatureSum(uint32_t center, const CurvatureFanTriangle* fan, size_t count,
                                        double* areaOut) {
  struct Spoke {
    uint32_t other;
    Vec3d normal;  // of the spoke's triangle, unit (zero if degenerate)
    double length;
  };
  Spoke local[64];
  std::vector<Spoke> heap;
  Spoke* spokes = local;
  if (2 * count > 64) {
    heap.resize(2 * count);
    spokes = heap.data();
  }
  size_t n = 0;
  double angleSum = 0, area = 0;
  for (size_t i = 0; i < count; ++i) {
    const CurvatureFanTriangle& t = fan[i];
    const int k = t.vertex[0] == center ? 0 : (t.vertex[1] == center ? 1 : 2);
    Vec3d p[3];
    for (int j = 0; j < 3; ++j) p[j] = Vec3d(t.position[j][0], t.position[j][1], t.position[j][2]);
    const curvature_detail::TriangleGeometry g = curvature_detail::triangleGeometry(p[0], p[1], p[2]);
    area += g.cornerArea[k];
    const Vec3d& x = p[k];
    const Vec3d e1 = p[(k + 1) % 3] - x, e2 = p[(k + 2) % 3] - x;
    angleSum += std::atan2(length(cross(e1, e2)), dot(e1, e2));
    spokes[n++] = {t.vertex[(k + 1) % 3], g.normal, length(e1)};
    spokes[n++] = {t.vertex[(k + 2) % 3], g.normal, length(e2)};
  }
  double integralAbsMean = 0;  // ¼ Σ ‖e‖·|β| over the interior spokes
  bool boundary = false;
  for (size_t i = 0; i < n; ++i) {
    size_t match = n, seen = 0;
    for (size_t j = 0; j < n; ++j) {
      if (j != i && spokes[j].other == spokes[i].other) match = j, ++seen;
    }
    if (seen != 1) {
      boundary = true;  // a boundary spoke (or a non-manifold one, which adds nothing)
      continue;
    }
    if (match < i) continue;
    const Vec3d& a = spokes[i].normal;
    const Vec3d& b = spokes[match].normal;
    integralAbsMean += 0.25 * spokes[i].length * std::atan2(length(cross(a, b)), dot(a, b));
  }
  if (areaOut) *areaOut = area;
  return absolutePrincipalCurvatureSum(angleSum, boundary, integralAbsMean, area);
}

}  // namespace geri
