// Mesh smoothing: explicit Laplacian steps with the uniform (umbrella) or the cotangent
// operator, and Taubin's λ|μ smoothing without shrinkage.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/op_options.h"

#include <cmath>
#include <string>
#include <type_traits>

namespace geri {

enum class SmoothMethod { Laplacian, Cotan, Taubin };
// The operator of Taubin's steps; Unset: not given (uniform).
enum class SmoothWeights { Uniform, Cotan, Unset = -1 };

// The pass-band frequency Taubin's μ is derived from when it is not given: k_PB = 1/λ + 1/μ
// (Taubin 1995, "A signal processing approach to fair surface design", §4: values of k_PB from
// 0.01 to 0.1 give good results).
constexpr double kTaubinPassBand = 0.1;

struct SmoothOptions {
  SmoothMethod method = SmoothMethod::Taubin;
  int iterations = 10;  // taubin: each iteration is one λ step and one μ step
  float lambda = 0.5f;
  float mu = NAN;  // taubin only; NaN: 1/(kTaubinPassBand − 1/λ)
  SmoothWeights weights = SmoothWeights::Unset;
  bool keepBoundary = true;
  bool keepCreases = true;
  float creaseAngle = NAN;  // degrees; NaN: kDefaultSmoothCreaseAngle
};

constexpr float kDefaultSmoothCreaseAngle = 60.0f;

// Taubin's μ for these options: the given one, or the one k_PB = 0.1 gives with λ.
inline double taubinMu(const SmoothOptions& o) {
  return std::isnan(o.mu) ? 1.0 / (kTaubinPassBand - 1.0 / double(o.lambda)) : double(o.mu);
}

// Taubin's rule between his two steps, 0 < λ < −μ (Taubin 1995, §4), so that the pass band
// k_PB = 1/λ + 1/μ is above 0 (the μ derived from k_PB = 0.1 always is): a given μ must lie below
// −λ. smooth() and the scene parser both refuse the rest, with this range in their message.
inline bool taubinMuAccepted(const SmoothOptions& o) { return std::isnan(o.mu) || double(o.mu) < -double(o.lambda); }
inline std::string taubinMuRangeText(const SmoothOptions& o) {
  return "expected mu ≥ -1 and below -lambda (" + OpOption::format(-o.lambda) + "; Taubin: 0 < λ < −μ)";
}

// The options' one declaration (op_options.h); smooth() refuses what lies outside these ranges,
// and a taubin μ that breaks the rule above. The other rules between options (μ and weights for
// taubin only, crease_angle not with smooth_creases) are the scene parser's
// (scene/src/geometry_ops.cpp).
template <class Options, class Visit>
std::enable_if_t<std::is_same_v<std::remove_const_t<Options>, SmoothOptions>> forEachOption(Options& o, Visit&& visit) {
  static const OpOption method =
      OpOption("method",
               "`laplacian`: x += λ·L(x) with the uniform (umbrella) operator L(x) = mean of the neighbours − x; "
               "`cotan`: the same with cotangent weights (Desbrun, Meyer, Schröder & Barr 1999); `taubin`: a λ step "
               "then a μ step per iteration, which keeps the mesh from shrinking (Taubin 1995)")
          .oneOf({{"laplacian", int(SmoothMethod::Laplacian)},
                  {"cotan", int(SmoothMethod::Cotan)},
                  {"taubin", int(SmoothMethod::Taubin)}},
                 "smoothing method");
  static const OpOption iterations =
      OpOption("iterations", "smoothing steps (taubin: each a λ step and a μ step)").between(1, 10000);
  static const OpOption lambda =
      OpOption("lambda", "the step: each vertex moves by λ times its Laplacian (1: onto its neighbours' weighted mean)")
          .between(0, 1)
          .open(true, false);
  static const OpOption mu =
      OpOption("mu",
               "taubin: the second, inflating step, below −λ; with λ it sets the pass band k_PB = 1/λ + 1/μ, below "
               "which frequencies are kept")
          .atLeast(-1)
          .unsetMeans("1/(0.1 − 1/λ): k_PB = 0.1 (−0.526 for λ = 0.5)")
          .typeText("number ≥ -1, below −`lambda`")
          .outOfRange("expected mu ≥ -1 and below -lambda (Taubin: 0 < λ < −μ)");
  static const OpOption weights =
      OpOption("weights", "taubin: the Laplacian's weights, uniform (umbrella) or cotangent")
          .oneOf({{"uniform", int(SmoothWeights::Uniform)}, {"cotan", int(SmoothWeights::Cotan)}}, "smoothing weights")
          .unsetMeans("`\"uniform\"`");
  // Negated flags (they clear keepBoundary, keepCreases), so that `geri mesh smooth` turns
  // them on with a plain flag.
  static const OpOption keepBoundary =
      OpOption("smooth_boundary", "smooth boundary vertices too, along the boundary (by default they stay where they are)")
          .clears();
  static const OpOption keepCreases =
      OpOption("smooth_creases",
               "smooth crease vertices too (by default a vertex on a crease, an edge whose faces meet at more than "
               "`crease_angle`, stays where it is)")
          .clears();
  static const OpOption creaseAngle = OpOption("crease_angle", "the angle between two faces' normals that makes their edge a crease")
                                          .between(0, 180)
                                          .typeText("degrees 0 to 180")
                                          .unsetMeans("60");
  visit(method, o.method);
  visit(iterations, o.iterations);
  visit(lambda, o.lambda);
  visit(mu, o.mu);
  visit(weights, o.weights);
  visit(keepBoundary, o.keepBoundary);
  visit(keepCreases, o.keepCreases);
  visit(creaseAngle, o.creaseAngle);
}

// What smooth() found and did, for the stage report.
struct SmoothStats {
  size_t fixedBoundary = 0;  // boundary vertices held (keep_boundary)
  size_t fixedCrease = 0;    // crease vertices held (keep_creases), not counting boundary ones
  double mu = 0;             // taubin: the μ used
};

// Smooths `mesh`'s positions by explicit (Jacobi) steps: every vertex's new position comes from
// its neighbours' old ones, so the result does not depend on the order or the thread count.
// Faces, UVs, vertex colours and materials are kept; normals (stale) and vertex attributes
// (computed from the old positions) are dropped. Cotangent weights (method cotan, or taubin with
// weights cotan) are recomputed each step from the current positions and need triangles; an
// edge's weight ½(cot α + cot β) is clamped at 0 where α + β > π (obtuse opposite angles), each
// cotangent at cot 1° (slivers), and a vertex whose weights are all 0 takes the uniform ones.
// Throws InputError naming `source` for options outside their declared ranges, for a taubin μ
// not below −λ, or for cotangent weights on a mesh with non-triangular faces.
PolygonMesh smooth(const PolygonMesh& mesh, const SmoothOptions& options, const std::string& source,
                   SmoothStats* stats = nullptr);

}  // namespace geri
