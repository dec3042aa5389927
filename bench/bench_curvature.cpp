// Accuracy and speed of geri::estimateCurvature on analytic surfaces (sphere, torus R = 1 r = 0.4,
// ellipsoid (1, 0.7, 0.4), paraboloid z = (x² + y²)/2), regular, jittered and irregular
// (jittered + Delaunay flips), from 1k to 256k vertices.
//
// Error: mean over the measured vertices of |est − exact| / max(|exact|, 0.1), for H and K of
//   one-ring  cotangent H and angle-defect K (the discrete set)
//   tensor    (k1 + k2)/2 and k1·k2 of the Rusinkiewicz estimator
//   fit1/fit2 the same of the height-function fit over 1 and 2 rings
// Time: seconds per million vertices of the whole estimateCurvature call with only that set
// switched on (and of the default call, discrete + fit2), best of a few interleaved repeats, on 1
// and on 2 threads (tbb::global_control). Other work on the machine shows in them: the load
// average is printed at the start and the end.
// Floor: positions are floats, whose rounding (~3e-8 at unit scale) bounds every estimator's
// error from below by ~ε/h² — visible from ~64k vertices on the regular meshes.
// Affine: E_ξ = mean ‖ξ(A·M) − A·ξ(M)‖ / ‖A·ξ(M)‖ and E_Ka = mean |K_a(A·M) − K_a(M)| / |K_a(M)|
// for equi-affine maps A of growing spectral radius (with the median and 99th percentile of the
// K_a errors, and the share of vertices defined in both), and the errors against the closed
// forms, for both affine estimators (Fit and Tensor) at 1k to 64k vertices.
//
//   build/bin/bench_curvature [--sizes 1000,4000,16000,64000,256000] [--repeats K] [--no-timing]
//   build/bin/bench_curvature --affine [--sizes ...]   only the affine tables, at the given sizes
#include "geometry/fixtures/curvature_test_surfaces.h"
#include "geri/geometry/curvature.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

using namespace geri;
using namespace geri::curvature_test;
using Clock = std::chrono::steady_clock;

namespace {

struct Config {
  const char* name;
  CurvatureOptions options;
  bool errors = true;  // false: timed only
};

std::vector<Config> configs() {
  CurvatureOptions oneRing;
  oneRing.principal = false;
  CurvatureOptions tensor;
  tensor.discrete = false;
  tensor.method = PrincipalCurvatureMethod::Tensor;
  CurvatureOptions fit1;
  fit1.discrete = false;
  fit1.rings = 1;
  CurvatureOptions fit2;
  fit2.discrete = false;
  fit2.rings = 2;
  return {{"one-ring", oneRing}, {"tensor", tensor}, {"fit1", fit1}, {"fit2", fit2}, {"default", {}, false}};
}

struct Errors {
  double mean = 0, gaussian = 0;
  size_t counted = 0;
};

Errors errorsOf(const SurfaceMesh& mesh, const CurvatureField& field) {
  Errors e;
  const bool principal = !field.k1.empty();
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    if (!mesh.measured[v] || !field.valid[v]) continue;
    const ExactCurvature exact = exactAt(mesh, v);
    const double h = principal ? 0.5 * (field.k1[v] + field.k2[v]) : field.meanCurvature[v];
    const double k = principal ? field.k1[v] * field.k2[v] : field.gaussianCurvature[v];
    e.mean += relativeError(h, exact.mean());
    e.gaussian += relativeError(k, exact.gaussian());
    ++e.counted;
  }
  if (e.counted) {
    e.mean /= double(e.counted);
    e.gaussian /= double(e.counted);
  }
  return e;
}

// Best wall-clock seconds per million vertices of each configuration on 1 and on 2 threads, the
// repeats interleaved (configuration, thread count) so a change in the machine's load while the
// benchmark runs touches all of them alike.
void timeConfigs(const SurfaceMesh& mesh, const std::vector<Config>& sets, int repeats, std::vector<double>& one,
                 std::vector<double>& two) {
  one.assign(sets.size(), 1e300);
  two.assign(sets.size(), 1e300);
  for (int r = 0; r < repeats; ++r)
    for (int threads : {1, 2}) {
      tbb::global_control limit(tbb::global_control::max_allowed_parallelism, size_t(threads));
      for (size_t i = 0; i < sets.size(); ++i) {
        const auto start = Clock::now();
        const CurvatureField field = estimateCurvature(mesh.positions, mesh.triangles, sets[i].options);
        const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
        double& best = threads == 1 ? one[i] : two[i];
        best = std::min(best, seconds * 1e6 / double(mesh.positions.size()));
      }
    }
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n == 0 ? 0 : (n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]));
}

// The 1-, 5- and 15-minute load averages (Linux), so the timings can be read against other work.
std::string loadAverage() {
  std::FILE* f = std::fopen("/proc/loadavg", "r");
  if (!f) return "unknown";
  char text[64] = {};
  const bool ok = std::fgets(text, sizeof text, f) != nullptr;
  std::fclose(f);
  std::string s = ok ? text : "unknown";
  const size_t third = s.find(' ', s.find(' ', s.find(' ') + 1) + 1);
  return third == std::string::npos ? s : s.substr(0, third);
}

std::vector<int> parseSizes(const char* text) {
  std::vector<int> sizes;
  for (const char* p = text; *p;) {
    sizes.push_back(std::atoi(p));
    while (*p && *p != ',') ++p;
    if (*p == ',') ++p;
  }
  return sizes;
}

void affineReport(int vertices, PrincipalCurvatureMethod method) {
  CurvatureOptions options;
  options.affine = true;
  options.discrete = false;
  options.method = method;
  std::printf("\nAffine structures at ~%d vertices (%s): closed-form errors, then invariance\n", vertices,
              method == PrincipalCurvatureMethod::Fit ? "quartic fit over 3 rings" : "co-normal, tensor K, 2 rings");
  std::printf("  %-10s %-10s %8s %10s %10s %10s\n", "surface", "layout", "valid", "err xi", "err Ha", "err Ka");
  for (Surface s : {Surface::Sphere, Surface::Ellipsoid})
    for (Layout layout : {Layout::Regular, Layout::Jittered, Layout::Irregular}) {
      const SurfaceMesh mesh = makeSurfaceMesh(s, layout, vertices);
      const CurvatureField field = estimateCurvature(mesh.positions, mesh.triangles, options);
      const double abc = s == Surface::Sphere ? 1.0 : kEllipsoidAxes[0] * kEllipsoidAxes[1] * kEllipsoidAxes[2];
      double ex = 0, eh = 0, ek = 0;
      size_t n = 0;
      for (size_t v = 0; v < mesh.positions.size(); ++v) {
        if (!field.valid[v]) continue;
        const Vec3d exact = Vec3d(mesh.positions[v]) * (-1 / std::sqrt(abc));
        ex += curvature_detail::length(Vec3d(field.affineNormal[v]) - exact) / curvature_detail::length(exact);
        eh += std::abs(field.affineMeanCurvature[v] * std::sqrt(abc) - 1);
        ek += std::abs(field.affineGaussianCurvature[v] * abc - 1);
        ++n;
      }
      std::printf("  %-10s %-10s %7.1f%% %10.2e %10.2e %10.2e\n", surfaceName(s), layoutName(layout),
                  100.0 * double(n) / double(mesh.positions.size()), ex / double(n), eh / double(n), ek / double(n));
    }
  std::printf("  %-10s %-10s %8s %10s %10s %10s %10s %10s %8s\n", "surface", "layout", "sigma", "E_xi", "E_Ha", "E_Ka",
              "Ka med", "Ka 99%", "valid");
  for (Surface s : {Surface::Sphere, Surface::Ellipsoid})
    for (Layout layout : {Layout::Regular, Layout::Irregular}) {
      const SurfaceMesh mesh = makeSurfaceMesh(s, layout, vertices);
      const CurvatureField base = estimateCurvature(mesh.positions, mesh.triangles, options);
      Random random(7);
      for (double sigma : {1.5, 2.0, 4.0, 8.0}) {
        double a[9];
        equiAffine(random, sigma, a);
        std::vector<Vec3f> mapped(mesh.positions.size());
        for (size_t v = 0; v < mapped.size(); ++v) mapped[v] = curvature_detail::toVec3f(apply(a, Vec3d(mesh.positions[v])));
        const CurvatureField moved = estimateCurvature(mapped, mesh.triangles, options);
        double ex = 0, eh = 0, ek = 0;
        size_t n = 0;
        std::vector<double> gaussianErrors;
        for (size_t v = 0; v < mapped.size(); ++v) {
          if (!base.valid[v] || !moved.valid[v]) continue;
          gaussianErrors.push_back(std::abs(moved.affineGaussianCurvature[v] - base.affineGaussianCurvature[v]) /
                                   std::abs(base.affineGaussianCurvature[v]));
          const Vec3d expected = apply(a, Vec3d(base.affineNormal[v]));
          ex += curvature_detail::length(Vec3d(moved.affineNormal[v]) - expected) / curvature_detail::length(expected);
          eh += std::abs(moved.affineMeanCurvature[v] - base.affineMeanCurvature[v]) / std::abs(base.affineMeanCurvature[v]);
          ek += std::abs(moved.affineGaussianCurvature[v] - base.affineGaussianCurvature[v]) /
                std::abs(base.affineGaussianCurvature[v]);
          ++n;
        }
        std::sort(gaussianErrors.begin(), gaussianErrors.end());
        const auto quantile = [&](double q) {
          return gaussianErrors.empty() ? 0.0 : gaussianErrors[size_t(q * double(gaussianErrors.size() - 1))];
        };
        std::printf("  %-10s %-10s %8.1f %10.2e %10.2e %10.2e %10.2e %10.2e %7.1f%%\n", surfaceName(s),
                    layoutName(layout), sigma, ex / double(n), eh / double(n), ek / double(n), quantile(0.5),
                    quantile(0.99), 100.0 * double(n) / double(mapped.size()));
      }
    }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {1000, 4000, 16000, 64000, 256000};
  int repeats = 3;
  bool timing = true, affineOnly = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--sizes") && i + 1 < argc) sizes = parseSizes(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-timing")) timing = false;
    else if (!std::strcmp(argv[i], "--affine")) affineOnly = true;
    else {
      std::fprintf(stderr, "usage: bench_curvature [--sizes N,N,...] [--repeats K] [--no-timing] [--affine]\n");
      return 2;
    }
  }
  if (affineOnly) {
    for (PrincipalCurvatureMethod method : {PrincipalCurvatureMethod::Fit, PrincipalCurvatureMethod::Tensor})
      for (int size : sizes) affineReport(size, method);
    return 0;
  }
  const std::vector<Config> sets = configs();
  std::printf("bench_curvature: %u hardware threads, load average %s at the start\n\n",
              std::thread::hardware_concurrency(), loadAverage().c_str());
  std::printf("Mean relative error |est - exact| / max(|exact|, 0.1) of H and K\n");
  std::printf("%-10s %-9s %7s", "surface", "layout", "verts");
  for (const Config& c : sets)
    if (c.errors) std::printf(" | %9s H %9s K", c.name, "");
  std::printf("\n");
  struct TimingRow {
    std::string label;
    size_t vertices = 0;
    std::vector<double> one, two;
  };
  std::vector<TimingRow> timings;
  for (Layout layout : {Layout::Regular, Layout::Jittered, Layout::Irregular})
    for (Surface s : {Surface::Sphere, Surface::Torus, Surface::Ellipsoid, Surface::Paraboloid})
      for (int size : sizes) {
        const SurfaceMesh mesh = makeSurfaceMesh(s, layout, size);
        std::printf("%-10s %-9s %7zu", surfaceName(s), layoutName(layout), mesh.positions.size());
        for (const Config& c : sets) {
          if (!c.errors) continue;
          const Errors e = errorsOf(mesh, estimateCurvature(mesh.positions, mesh.triangles, c.options));
          std::printf(" | %11.2e %11.2e", e.mean, e.gaussian);
        }
        std::printf("\n");
        std::fflush(stdout);
        if (timing) {
          TimingRow row;
          row.label = std::string(surfaceName(s)) + " " + layoutName(layout) + " " + std::to_string(mesh.positions.size());
          row.vertices = size_t(size);
          // Small meshes repeat more, so every configuration is timed over at least ~0.2 s.
          timeConfigs(mesh, sets, std::max(repeats, int(200000 / mesh.positions.size())), row.one, row.two);
          timings.push_back(row);
        }
      }
  if (timing) {
    const size_t fit2 = 3, oneRing = 0;
    std::printf("\nSeconds per million vertices, 1 thread / 2 threads: the whole estimateCurvature call with only\n"
                "that set on (default: discrete + fit2), best of the repeats; fit2/one-ring on 1 thread\n");
    std::printf("%-32s", "mesh");
    for (const Config& c : sets) std::printf(" | %8s 1T    2T", c.name);
    std::printf(" | fit2/one-ring\n");
    for (const TimingRow& row : timings) {
      std::printf("%-32s", row.label.c_str());
      for (size_t i = 0; i < row.one.size(); ++i) std::printf(" | %8.3f %6.3f", row.one[i], row.two[i]);
      std::printf(" | %6.2f\n", row.one[fit2] / row.one[oneRing]);
    }
    std::printf("\nMedian over the 12 meshes of each size\n%-32s", "vertices");
    for (const Config& c : sets) std::printf(" | %8s 1T    2T", c.name);
    std::printf(" | fit2/one-ring\n");
    for (int size : sizes) {
      std::vector<std::vector<double>> one(sets.size()), two(sets.size());
      std::vector<double> ratio;
      for (const TimingRow& row : timings) {
        if (row.vertices != size_t(size)) continue;
        for (size_t i = 0; i < sets.size(); ++i) {
          one[i].push_back(row.one[i]);
          two[i].push_back(row.two[i]);
        }
        ratio.push_back(row.one[fit2] / row.one[oneRing]);
      }
      std::printf("~%-31d", size);
      for (size_t i = 0; i < sets.size(); ++i) std::printf(" | %8.3f %6.3f", median(one[i]), median(two[i]));
      std::printf(" | %6.2f\n", median(ratio));
    }
  }
  for (PrincipalCurvatureMethod method : {PrincipalCurvatureMethod::Fit, PrincipalCurvatureMethod::Tensor})
    for (int size : {1000, 4000, 16000, 64000}) affineReport(size, method);
  std::printf("\nload average %s at the end\n", loadAverage().c_str());
  return 0;
}
