// Keyframe tracks against closed forms, quaternion interpolation, and the spacetime solver.
#include "geri/animation/path.h"
#include "geri/animation/rotation.h"
#include "geri/animation/spacetime.h"
#include "geri/animation/track.h"
#include "geri/core/error.h"

#include <doctest/doctest.h>

#include <cmath>

using namespace geri;

namespace {

Track<1> sampled(Interpolation kind, const std::vector<double>& times, double (*f)(double), double (*df)(double) = nullptr) {
  Track<1> track;
  track.interpolation = kind;
  for (double t : times) {
    Keyframe<1> k;
    k.time = t;
    k.value = {f(t)};
    if (df) k.inTangent = k.outTangent = {df(t)};
    track.keys.push_back(k);
  }
  return track;
}

double square(double t) { return t * t; }
double cube(double t) { return t * t * t - 2 * t; }
double cubeSlope(double t) { return 3 * t * t - 2; }
double line(double t) { return 3 * t - 1; }

}  // namespace

TEST_SUITE("animation") {
  TEST_CASE("step, linear and the extrapolations") {
    const Track<1> steps = sampled(Interpolation::Step, {0, 1, 3}, square);
    CHECK(steps.evaluate(0.99)[0] == 0);
    CHECK(steps.evaluate(1.5)[0] == 1);
    CHECK(steps.evaluate(3)[0] == 9);
    Track<1> lin = sampled(Interpolation::Linear, {0, 1, 3}, square);
    CHECK(lin.evaluate(2)[0] == doctest::Approx(5));  // halfway between 1 and 9
    CHECK(lin.evaluate(-1)[0] == 0);                  // hold
    CHECK(lin.evaluate(7)[0] == 9);
    lin.extrapolation = Extrapolation::Cycle;
    CHECK(lin.evaluate(5)[0] == doctest::Approx(lin.evaluate(2)[0]));  // span 3
    CHECK(lin.evaluate(-1)[0] == doctest::Approx(lin.evaluate(2)[0]));
  }

  TEST_CASE("catmull-rom reproduces a quadratic between its interior keys") {
    // Its tangents are central differences, exact for quadratics at uniform spacing.
    const Track<1> cr = sampled(Interpolation::CatmullRom, {0, 0.5, 1, 1.5, 2, 2.5}, square);
    for (double t = 0.5; t <= 2.0; t += 0.0625) CHECK(cr.evaluate(t)[0] == doctest::Approx(t * t).epsilon(1e-12));
  }

  TEST_CASE("hermite with exact tangents, and bezier with handles at thirds, reproduce a cubic") {
    const std::vector<double> times{-1, 0.2, 0.7, 2};
    const Track<1> h = sampled(Interpolation::Hermite, times, cube, cubeSlope);
    Track<1> b = sampled(Interpolation::Bezier, times, cube);
    // Handles a third of the segment away in time, along the slope: x(s) is linear, y(s) the cubic.
    for (size_t i = 0; i < b.keys.size(); ++i) {
      Keyframe<1>& k = b.keys[i];
      const double before = i > 0 ? k.time - b.keys[i - 1].time : 0, after = i + 1 < b.keys.size() ? b.keys[i + 1].time - k.time : 0;
      k.inTime = -before / 3;
      k.outTime = after / 3;
      k.inTangent = {-cubeSlope(k.time) * before / 3};
      k.outTangent = {cubeSlope(k.time) * after / 3};
    }
    for (double t = -1; t <= 2; t += 0.05) {
      CHECK(h.evaluate(t)[0] == doctest::Approx(cube(t)).epsilon(1e-12));
      CHECK(b.evaluate(t)[0] == doctest::Approx(cube(t)).epsilon(1e-9));
    }
  }

  TEST_CASE("bezier with uneven handles: time is solved, not assumed linear") {
    Track<1> b;
    b.interpolation = Interpolation::Bezier;
    Keyframe<1> k0, k1;
    k0.time = 0, k0.value = {0}, k0.outTime = 0.8, k0.outTangent = {0};  // ease out slowly
    k1.time = 1, k1.value = {1}, k1.inTime = -0.1, k1.inTangent = {0};
    b.keys = {k0, k1};
    // With x(s) = 3·0.8·s(1−s)² + 3·0.9·s²(1−s) + s³ and y(s) = 3s² − 2s³, at s = ½: x = 0.7625
    // (a linear-time reading would give y(0.7625) = 0.86 instead).
    CHECK(b.evaluate(0.7625)[0] == doctest::Approx(0.5).epsilon(1e-9));
    CHECK(b.evaluate(0)[0] == 0);
    CHECK(b.evaluate(1)[0] == 1);
  }

  TEST_CASE("bspline: reproduces lines, averages at the knots, holds constants") {
    const Track<1> bs = sampled(Interpolation::BSpline, {0, 1, 2, 3, 4, 5}, line);
    for (double t = 1; t <= 4; t += 0.125) CHECK(bs.evaluate(t)[0] == doctest::Approx(line(t)).epsilon(1e-12));
    const Track<1> sq = sampled(Interpolation::BSpline, {0, 1, 2, 3}, square);
    CHECK(sq.evaluate(1)[0] == doctest::Approx((0 + 4 * 1 + 4) / 6.0));  // (v0 + 4v1 + v2)/6
  }

  TEST_CASE("slerp: unit, the short arc, constant angular velocity") {
    const Quaternion a = Quaternion::fromAxisAngle({0, 0, 1}, 0.2), b = Quaternion::fromAxisAngle({0, 0, 1}, 1.4);
    for (double t = 0; t <= 1; t += 0.1) {
      const Quaternion q = slerp(a, b, t);
      CHECK(q.norm() == doctest::Approx(1).epsilon(1e-12));
      const Vec3f x = q.rotate({1, 0, 0});
      CHECK(std::atan2(x.y, x.x) == doctest::Approx(0.2 + 1.2 * t).epsilon(1e-5));
    }
    // −b is the same rotation: the path still takes the 1.2 rad arc, not the 2π − 1.2 one.
    const Quaternion negated{-b.w, -b.x, -b.y, -b.z};
    const Vec3f mid = slerp(a, negated, 0.5).rotate({1, 0, 0});
    CHECK(std::atan2(mid.y, mid.x) == doctest::Approx(0.8).epsilon(1e-5));
  }

  TEST_CASE("squad passes through its keys and, about one axis at even steps, turns evenly between inner keys") {
    std::vector<double> times{0, 1, 2, 3};
    std::vector<Quaternion> keys;
    for (double angle : {0.0, 0.5, 1.0, 1.5}) keys.push_back(Quaternion::fromAxisAngle({0, 1, 0}, angle));
    for (size_t i = 0; i < keys.size(); ++i) CHECK(std::fabs(dot(squad(times, keys, times[i]), keys[i])) == doctest::Approx(1));
    // Between keys that both have neighbours, the inner control points equal the keys and squad
    // is slerp; the end segments, whose outer neighbour is missing, ease in and out.
    for (double t = 1; t <= 2; t += 0.05) {
      const Vec3f x = squad(times, keys, t).rotate({1, 0, 0});
      CHECK(std::atan2(-x.z, x.x) == doctest::Approx(0.5 * t).epsilon(1e-5));
      CHECK(squad(times, keys, t).norm() == doctest::Approx(1).epsilon(1e-12));
    }
    // Through keys about different axes it stays unit and continuous.
    keys[2] = Quaternion::fromAxisAngle({1, 0, 0}, 0.7);
    Quaternion previous = squad(times, keys, 0);
    for (double t = 0.01; t <= 3; t += 0.01) {
      const Quaternion q = squad(times, keys, t);
      CHECK(std::fabs(dot(q, previous)) > 0.999);
      previous = q;
    }
  }

  TEST_CASE("spacetime: ends held at rest, the equation of motion, least fuel, a straight minimum-jerk path") {
    SpacetimeProblem p;
    p.from = {0, 0, 0};
    p.to = {2, 1, 0};
    p.t0 = 0;
    p.t1 = 2;
    p.steps = 200;
    for (double g : {0.0, -9.81}) {
      CAPTURE(g);
      p.gravity = {0, g, 0};
      const SpacetimeMotion m = planSpacetimeMotion(p);
      REQUIRE(m.positions.size() == 201);
      CHECK(m.positions.front() == p.from);
      CHECK(m.positions.back() == p.to);
      const double h = 2.0 / 200;
      // At rest: the speed out of the start and into the end is O(h) (the smoothstep's, 3·|Δ|·h/T²).
      for (int a = 0; a < 3; ++a) {
        CHECK(std::fabs(m.positions[1][a] - m.positions[0][a]) / h < 0.02);
        CHECK(std::fabs(m.positions[200][a] - m.positions[199][a]) / h < 0.02);
      }
      double worstPath = 0, worstLine = 0;
      for (size_t k = 1; k + 1 < m.positions.size(); ++k) {
        // m·x'' − f − m·g = 0 at every interior time.
        for (int a = 0; a < 3; ++a) {
          const double acc = (m.positions[k + 1][a] - 2 * m.positions[k][a] + m.positions[k - 1][a]) / (h * h);
          CHECK(acc - m.forces[k][a] - p.gravity[size_t(a)] == doctest::Approx(0).epsilon(1e-6).scale(100));
        }
        // min ∫|x'' − g|² with x, x' fixed at both ends is the same cubic for any constant g
        // (∫x'' is fixed by the end velocities): x = from + (to − from)(3s² − 2s³).
        const double s = m.times[k] / 2, shape = 3 * s * s - 2 * s * s * s;
        for (int a = 0; a < 3; ++a)
          worstPath = std::max(worstPath, std::fabs(m.positions[k][a] - (p.from[a] + (p.to[a] - p.from[a]) * shape)));
        worstLine = std::max(worstLine, std::fabs(m.positions[k][0] / 2 - m.positions[k][1]));  // on the segment
      }
      CHECK(worstPath < 1e-3);  // second order in h
      CHECK(worstLine < 1e-9);
      // Least fuel: nudging an interior point costs more.
      // Least fuel: nudging an interior point costs more (the ends' rows, x_{-1} = x_1 mirrored,
      // are not touched by the nudge and count as in the solver, by the trapezoid rule).
      auto fuelOf = [&](const SpacetimeMotion& motion) {
        double fuel = 0;
        const size_t n = motion.positions.size() - 1;
        for (size_t k = 0; k <= n; ++k)
          for (int a = 0; a < 3; ++a) {
            const double before = motion.positions[k == 0 ? 1 : k - 1][a], after = motion.positions[k == n ? n - 1 : k + 1][a];
            const double acc = (after - 2 * motion.positions[k][a] + before) / (h * h);
            const double f = p.mass * (acc - p.gravity[size_t(a)]);
            fuel += f * f * h * (k == 0 || k == n ? 0.5 : 1.0);
          }
        return fuel;
      };
      CHECK(fuelOf(m) == doctest::Approx(m.fuel).epsilon(1e-9));
      SpacetimeMotion nudged = m;
      nudged.positions[100][1] += 1e-3;
      CHECK(fuelOf(nudged) > m.fuel);
    }
    SpacetimeProblem bad = p;
    bad.t1 = 0;
    CHECK_THROWS_AS(planSpacetimeMotion(bad), InputError);
    bad = p;
    bad.steps = 2;
    CHECK_THROWS_AS(planSpacetimeMotion(bad), InputError);
  }
}

TEST_SUITE("animation") {
  TEST_CASE("paths: constant speed along a Bézier circle, exact lengths on lines, frames") {
    // A unit circle from four quarter arcs, handles at k = 4(√2 − 1)/3: radius error < 3e-4.
    const double k = 4 * (std::sqrt(2.0) - 1) / 3;
    std::vector<Point3> c{{1, 0, 0}, {1, k, 0}, {k, 1, 0}, {0, 1, 0}, {-k, 1, 0}, {-1, k, 0}, {-1, 0, 0},
                          {-1, -k, 0}, {-k, -1, 0}, {0, -1, 0}, {k, -1, 0}, {1, -k, 0}, {1, 0, 0}};
    const CubicPath circle(PathKind::Bezier, c);
    CHECK(circle.length() == doctest::Approx(2 * M_PI).epsilon(3e-4));
    // Equal arc lengths give equal chords: constant speed.
    const int n = 64;
    for (int i = 0; i < n; ++i) {
      const Point3 a = circle.positionAt(circle.length() * i / n), b = circle.positionAt(circle.length() * (i + 1) / n);
      const double chord = std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]));
      CHECK(chord == doctest::Approx(2 * std::sin(M_PI / n)).epsilon(1e-3));
      // The frame: tangent along the motion, normal to the centre, binormal +z.
      const PathFrame f = circle.frameAt(circle.length() * i / n);
      CHECK(f.normal[0] * f.position[0] + f.normal[1] * f.position[1] == doctest::Approx(-1).epsilon(1e-3));
      CHECK(f.binormal[2] == doctest::Approx(1).epsilon(1e-6));
      CHECK(f.tangent[0] * f.normal[0] + f.tangent[1] * f.normal[1] + f.tangent[2] * f.normal[2] ==
            doctest::Approx(0).scale(1));
    }
    // A straight B-spline with unevenly spaced control points: distance along it is arc length.
    const CubicPath line(PathKind::BSpline, {{0, 0, 0}, {0.1, 0, 0}, {1.5, 0, 0}, {1.7, 0, 0}, {4, 0, 0}});
    const double start = line.positionAt(0)[0];
    for (double s = 0; s <= line.length(); s += line.length() / 10)
      CHECK(line.positionAt(s)[0] - start == doctest::Approx(s).epsilon(1e-9));
    const PathFrame straight = line.frameAt(1.0);  // no curvature anywhere: any perpendicular, unit
    CHECK(straight.tangent[0] == doctest::Approx(1));
    CHECK(straight.normal[0] == doctest::Approx(0).scale(1));
    CHECK(std::sqrt(straight.normal[1] * straight.normal[1] + straight.normal[2] * straight.normal[2]) == doctest::Approx(1));
    CHECK_THROWS_AS(CubicPath(PathKind::Bezier, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}), InputError);
    CHECK_THROWS_AS(CubicPath(PathKind::BSpline, {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}), InputError);
  }
}

#include "geri/core/cubic_basis.h"

TEST_SUITE("animation") {
  TEST_CASE("cubic bases: one Bezier segment written as B-spline, Catmull-Rom and Hermite converts back to itself") {
    using P = std::array<double, 3>;
    const P p0{0, 0, 0}, p1{1, 2, 0}, p2{3, 2, 1}, p3{4, 0, 2};
    auto lin = [](std::initializer_list<std::pair<double, P>> terms) {
      P r{0, 0, 0};
      for (const auto& [w, p] : terms)
        for (int k = 0; k < 3; ++k) r[k] += w * p[k];
      return r;
    };
    // The other forms of the same segment, by inverting each conversion by hand.
    const std::vector<P> bspline{lin({{6, p0}, {-7, p1}, {2, p2}}), lin({{2, p1}, {-1, p2}}), lin({{-1, p1}, {2, p2}}),
                                 lin({{2, p1}, {-7, p2}, {6, p3}})};
    const std::vector<P> catmull{lin({{1, p3}, {-6, p1}, {6, p0}}), p0, p3, lin({{1, p0}, {6, p3}, {-6, p2}})};
    const std::vector<P> hermitePoints{p0, p3}, hermiteTangents{lin({{3, p1}, {-3, p0}}), lin({{3, p3}, {-3, p2}})};
    for (const auto& converted : {toBezierControls<3>(CubicBasis::BSpline, bspline),
                                  toBezierControls<3>(CubicBasis::CatmullRom, catmull),
                                  toBezierControls<3>(CubicBasis::Hermite, hermitePoints, hermiteTangents)}) {
      REQUIRE(converted.size() == 4);
      const std::vector<P> expected{p0, p1, p2, p3};
      for (size_t i = 0; i < 4; ++i)
        for (int k = 0; k < 3; ++k) CHECK(converted[i][k] == doctest::Approx(expected[i][k]).epsilon(1e-12));
    }
    // And a B-spline evaluated by its own basis functions matches its Bezier form at every t.
    const std::vector<P> poly{{0, 0, 0}, {1, 3, 0}, {2, -1, 1}, {4, 2, 0}, {5, 0, 3}};
    const std::vector<P> bez = toBezierControls<3>(CubicBasis::BSpline, poly);
    REQUIRE(bez.size() == 7);
    for (size_t seg = 0; seg < 2; ++seg)
      for (double t : {0.0, 0.3, 0.5, 0.9}) {
        const double b0 = (1 - t) * (1 - t) * (1 - t) / 6, b1 = (3 * t * t * t - 6 * t * t + 4) / 6,
                     b2 = (-3 * t * t * t + 3 * t * t + 3 * t + 1) / 6, b3 = t * t * t / 6;
        const double w = 1 - t;
        for (int k = 0; k < 3; ++k) {
          const double direct = b0 * poly[seg][k] + b1 * poly[seg + 1][k] + b2 * poly[seg + 2][k] + b3 * poly[seg + 3][k];
          const double viaBezier = w * w * w * bez[3 * seg][k] + 3 * w * w * t * bez[3 * seg + 1][k] +
                                   3 * w * t * t * bez[3 * seg + 2][k] + t * t * t * bez[3 * seg + 3][k];
          CHECK(viaBezier == doctest::Approx(direct).epsilon(1e-12));
        }
      }
    CHECK_THROWS_AS(toBezierControls<3>(CubicBasis::Hermite, hermitePoints, {}), InputError);
    CHECK_THROWS_AS(toBezierControls<3>(CubicBasis::CatmullRom, {p0, p1, p2}), InputError);
    CHECK_THROWS_AS(toBezierControls<3>(CubicBasis::Bezier, {p0, p1, p2, p3, p0}), InputError);
  }

  TEST_CASE("arc length of a helix fitted by a B-spline: 2π·√(r² + c²) per turn") {
    // Control points of a uniform B-spline through which the helix (cos s, sin s, c·s) runs: for
    // a densely sampled helix, the spline approximates it to O(h²); its length per turn converges.
    const double r = 1, c = 0.2;
    const int perTurn = 64;
    std::vector<Point3> controls;
    const double h = 2 * M_PI / perTurn;
    // Control points that make the spline interpolate samples of the helix (the B-spline's point
    // at a knot is (a + 4b + c)/6; for x_i = R cos(ih) this gives b_i = x_i · 3/(2 + cos h)).
    const double radial = 3.0 / (2.0 + std::cos(h));
    for (int i = -1; i <= perTurn + 1; ++i)
      controls.push_back({r * radial * std::cos(i * h), r * radial * std::sin(i * h), c * i * h});
    const CubicPath helix(PathKind::BSpline, controls);
    const double expected = 2 * M_PI * std::sqrt(r * r + c * c);
    CHECK(helix.length() == doctest::Approx(expected).epsilon(1e-4));
  }
}
