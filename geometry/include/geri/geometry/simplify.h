// Simplification of triangle meshes by edge collapse: Garland–Heckbert quadrics (QEM) and the
// curvature-aware discrete differential error metric (DDEM).
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/op_options.h"

#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

namespace geri {

enum class SimplifyMethod { Qem, Ddem };

struct SimplifyOptions {
  SimplifyMethod method = SimplifyMethod::Qem;
  // The target: exactly one of these is set (the others left at 0 / NaN).
  size_t targetFaces = 0;
  double ratio = NAN;
  double maxError = NAN;
  // DDEM weights of the tangential term T and the curvature term C, applied after each term
  // is made scale-free (see simplify.cpp). C defaults to 0: on the models measured (fandisk,
  // a chamfered box) every weight tried made the result worse than T alone.
  double tangentWeight = 1.0;
  double curvatureWeight = 0.0;
  // Collapses that would leave a triangle of quality (4√3·area / Σ edge²) below this are refused.
  double minTriangleQuality = 0.05;
};

// The options' one declaration (op_options.h); simplify() accepts exactly these ranges.
template <class Options, class Visit>
std::enable_if_t<std::is_same_v<std::remove_const_t<Options>, SimplifyOptions>> forEachOption(Options& o, Visit&& visit) {
  static const OpOption method =
      OpOption("method",
               "Garland–Heckbert quadric error metric (1997), or the discrete differential error metric of Kim, Kim "
               "& Lee (2002), which adds a normal term (and optionally a curvature term) to the quadric and so keeps "
               "creases longer")
          .oneOf({{"qem", int(SimplifyMethod::Qem)}, {"ddem", int(SimplifyMethod::Ddem)}}, "simplification method");
  static const OpOption targetFaces =
      OpOption("target_faces", "stop at this many faces").atLeast(1).unsetMeans("—");
  static const OpOption ratio =
      OpOption("ratio", "stop at this fraction of the input's faces").between(0, 1).open(true, true).unsetMeans("—");
  static const OpOption maxError =
      OpOption("max_error",
               "stop before a collapse would cost more than this (relative to the bounding-box diagonal)")
          .atLeast(0)
          .unsetMeans("—");
  static const OpOption tangentWeight =
      OpOption("tangent_weight", "DDEM: weight of the normal term, after it is made scale-free").atLeast(0);
  static const OpOption curvatureWeight =
      OpOption("curvature_weight",
               "DDEM: weight of the curvature term, after it is made scale-free; off by default, because on the "
               "models measured so far it made results worse than the normal term alone")
          .atLeast(0);
  static const OpOption minTriangleQuality =
      OpOption("min_triangle_quality",
               "refuse collapses that leave a triangle of lower quality (4√3·area / Σ edge², 1 for equilateral)")
          .between(0, 1)
          .open(false, true);
  visit(method, o.method);
  visit(targetFaces, o.targetFaces);
  visit(ratio, o.ratio);
  visit(maxError, o.maxError);
  visit(tangentWeight, o.tangentWeight);
  visit(curvatureWeight, o.curvatureWeight);
  visit(minTriangleQuality, o.minTriangleQuality);
}

struct SimplifyStats {
  size_t facesIn = 0, facesOut = 0;
  size_t collapses = 0;
  size_t refusedTopology = 0, refusedFlip = 0, refusedQuality = 0;
  double maxCost = 0;  // the largest collapse cost taken (relative to the bounding-box diagonal)
};

// Simplifies a triangle mesh (InputError naming `source` otherwise, or for a bad target).
// Boundaries stay (constraint planes), manifoldness is kept (link condition), no face normal
// flips, needles are refused; UVs and normals are carried, seams respected.
PolygonMesh simplify(const PolygonMesh& mesh, const SimplifyOptions& options, const std::string& source,
                     SimplifyStats* stats = nullptr);

}  // namespace geri
