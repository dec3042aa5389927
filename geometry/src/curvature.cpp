#include "geri/geometry/curvature.h"

#include <cmath>

namespace geri {

double absolutePrincipalCurvatureSum(double angleSum, bool boundary, double integralAbsMean, double vertexArea) {
  if (!(vertexArea > 0)) return 0.0;
  const double gaussian = ((boundary ? M_PI : 2 * M_PI) - angleSum) / vertexArea;
  const double mean = integralAbsMean / vertexArea;
  return gaussian >= 0 ? 2 * mean : 2 * std::sqrt(mean * mean - gaussian);
}

}  // namespace geri
