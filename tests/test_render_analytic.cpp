// Whole-renderer tests against closed-form images computed here, independently of the renderer.
#include "geri/core/colormap.h"
#include "geri/geometry/curvature.h"
#include "geri/geometry/mesh_ops.h"
#include "geri/geometry/shapes.h"
#include "geri/renderer/camera.h"
#include "geri/renderer/render.h"

#include "common/vec3d.h"  // the geometry stage's double-precision vector, for the closed-form tracers

#include <doctest/doctest.h>

#include <cmath>
#include <initializer_list>
#include <cstring>

using namespace geri;

namespace {

// A diffuse-and-specular unit sphere at the origin on the plane y = -1, one point light.
struct AnalyticScene {
  Vec3f light{3, 5, 4};
  double lightIntensity = 30;
  double ambient = 0.2;
  Vec3f background{0.1f, 0.2f, 0.3f};
  double planeHalf = 6;
  Material sphereMaterial, planeMaterial;

  AnalyticScene() {
    sphereMaterial.kd = {0.7f, 0.5f, 0.3f};
    sphereMaterial.ka = {0.1f, 0.1f, 0.1f};
    sphereMaterial.ks = {0.3f, 0.3f, 0.3f};
    sphereMaterial.shininess = 20;
    planeMaterial.kd = {0.6f, 0.6f, 0.6f};
    planeMaterial.ka = {0.6f, 0.6f, 0.6f};
    planeMaterial.ks = {0, 0, 0};
  }

  Scene build(int width, int height, int spp) const {
    Scene s;
    s.render.width = width;
    s.render.height = height;
    s.render.spp = spp;
    s.camera.position = {0, 1.5f, 6};
    s.camera.lookAt = {0, 0, 0};
    s.camera.fovY = 40;
    s.ambient = Vec3f(float(ambient));
    s.background = background;
    s.materials = {sphereMaterial, planeMaterial};
    Light l;
    l.type = LightType::Point;
    l.position = light;
    l.intensity = Vec3f(float(lightIntensity));
    s.lights = {l};
    Object sphere;
    sphere.name = "sphere";
    sphere.kind = ShapeKind::Sphere;
    sphere.radius = 1;
    sphere.material = 0;
    Object plane;
    plane.name = "plane";
    plane.mesh = toTriangleMesh(makePlane(float(2 * planeHalf)));
    for (Vec3f& p : plane.mesh.positions) p.y -= 1;
    plane.mesh.triangleMaterials.assign(plane.mesh.triangleCount(), 1);
    plane.material = 1;
    s.objects.push_back(sphere);
    s.objects.push_back(std::move(plane));
    return s;
  }

  // Radiance along one ray, in double precision; `kind` says what it hit:
  // 0 background, 1 lit sphere, 2 lit plane, 3 shadowed plane.
  void radiance(const Vec3f& of, const Vec3f& df, double out[3], int& kind) const {
    const double o[3] = {of.x, of.y, of.z}, d[3] = {df.x, df.y, df.z};
    auto dot3 = [](const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    const double b = dot3(o, d), c = dot3(o, o) - 1, disc = b * b - c;
    double tSphere = INFINITY;
    if (disc >= 0) {
      const double t = -b - std::sqrt(disc);
      if (t > 0) tSphere = t;
    }
    double tPlane = INFINITY;
    if (d[1] < 0) {
      const double t = (-1 - o[1]) / d[1];
      const double x = o[0] + t * d[0], z = o[2] + t * d[2];
      if (std::fabs(x) <= planeHalf && std::fabs(z) <= planeHalf) tPlane = t;
    }
    if (std::isinf(tSphere) && std::isinf(tPlane)) {
      out[0] = background.x, out[1] = background.y, out[2] = background.z;
      kind = 0;
      return;
    }
    const bool onSphere = tSphere < tPlane;
    const double t = onSphere ? tSphere : tPlane;
    const double p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
    const double n[3] = {onSphere ? p[0] : 0, onSphere ? p[1] : 1, onSphere ? p[2] : 0};
    const Material& m = onSphere ? sphereMaterial : planeMaterial;
    double toL[3] = {light.x - p[0], light.y - p[1], light.z - p[2]};
    const double dist2 = dot3(toL, toL), dist = std::sqrt(dist2);
    for (double& x : toL) x /= dist;
    for (int i = 0; i < 3; ++i) out[i] = m.ka[i] * ambient;
    kind = onSphere ? 1 : 2;
    // Shadow: does the segment from the plane point to the light cross the sphere?
    bool shadowed = false;
    if (!onSphere) {
      const double bb = dot3(p, toL), cc = dot3(p, p) - 1, dd = bb * bb - cc;
      shadowed = dd >= 0 && -bb - std::sqrt(dd) > 0;
      if (shadowed) kind = 3;
    }
    const double nDotL = dot3(n, toL);
    if (shadowed || nDotL <= 0) return;
    const double v[3] = {-d[0], -d[1], -d[2]};
    const double r[3] = {2 * nDotL * n[0] - toL[0], 2 * nDotL * n[1] - toL[1], 2 * nDotL * n[2] - toL[2]};
    const double vDotR = std::max(0.0, dot3(v, r));
    for (int i = 0; i < 3; ++i)
      out[i] += (m.kd[i] * nDotL + m.ks[i] * std::pow(vDotR, m.shininess)) * lightIntensity / dist2;
  }
};

}  // namespace

TEST_SUITE("render_analytic") {
  TEST_CASE("sphere on a plane under a point light matches the closed form per pixel") {
    const int width = 80, height = 60, spp = 256;
    const AnalyticScene analytic;
    const Scene scene = analytic.build(width, height, spp);
    const Image image = render(scene);
    REQUIRE(image.channelNames == std::vector<std::string>{"R", "G", "B", "A"});

    // Box filter: a pixel is its mean over its square, here by a 16x16 grid of rays.
    const PerspectiveCamera camera(scene.camera, width, height);
    constexpr int kGrid = 16;
    int smoothPixels[4] = {0, 0, 0, 0};
    double sumError = 0, maxSmoothError = 0, maxEdgeError = 0;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        double expected[3] = {0, 0, 0};
        int firstKind = -1;
        bool smooth = true;
        double coverage = 0;
        for (int j = 0; j < kGrid; ++j)
          for (int i = 0; i < kGrid; ++i) {
            Vec3f o, d;
            camera.generateRay(x + (i + 0.5f) / kGrid, y + (j + 0.5f) / kGrid, o, d);
            double rgb[3];
            int kind;
            analytic.radiance(o, d, rgb, kind);
            for (int c = 0; c < 3; ++c) expected[c] += rgb[c] / (kGrid * kGrid);
            coverage += kind != 0 ? 1.0 / (kGrid * kGrid) : 0;
            if (firstKind < 0) firstKind = kind;
            smooth = smooth && kind == firstKind;
          }
        double error = std::fabs(image.at(x, y, 3) - coverage) * 0.1;
        for (int c = 0; c < 3; ++c) error = std::max(error, std::fabs(image.at(x, y, c) - expected[c]));
        sumError += error;
        if (smooth) {
          ++smoothPixels[firstKind];
          maxSmoothError = std::max(maxSmoothError, error / std::max(1.0, expected[0]));
        } else {
          maxEdgeError = std::max(maxEdgeError, error);
        }
      }
    // Every kind of region is present, so each term of the equation is exercised.
    for (int k = 0; k < 4; ++k) CHECK(smoothPixels[k] > 30);
    // Inside a region the estimate is an integral of a smooth function: both quadratures agree
    // to far better than a shading error would show (an ambient, falloff or exponent mistake
    // moves values by > 1e-2).
    CHECK(maxSmoothError < 2e-3);
    // Across silhouettes and shadow edges both see partial coverage, sampled differently:
    // with 256 stratified samples the covered fraction is off by a few percent at most.
    CHECK(maxEdgeError < 0.08);
    CHECK(sumError / (width * height) < 2e-3);
  }

  TEST_CASE("the same seed gives bit-identical images on 1 and 2 threads; another seed does not") {
    const AnalyticScene analytic;
    Scene scene = analytic.build(96, 64, 4);
    // A finely tessellated second object so the BVH has real depth.
    PolygonMesh box = makeBox({0.7f, 0.7f, 0.7f});
    Object cube;
    cube.name = "cube";
    cube.mesh = toTriangleMesh(box);
    for (Vec3f& p : cube.mesh.positions) p += Vec3f(1.6f, -0.65f, 0.5f);
    cube.mesh.triangleMaterials.assign(cube.mesh.triangleCount(), 0);
    cube.material = 0;
    scene.objects.push_back(cube);
    scene.render.aovs = {"Z", "N", "albedo", "objectId"};
    RenderOptions one, two;
    one.threads = 1;
    two.threads = 2;
    const Image a = render(scene, one);
    const Image b = render(scene, two);
    REQUIRE(a.pixels.size() == b.pixels.size());
    CHECK(std::memcmp(a.pixels.data(), b.pixels.data(), a.pixels.size() * sizeof(float)) == 0);
    scene.render.seed = 7;
    const Image c = render(scene, two);
    CHECK(std::memcmp(a.pixels.data(), c.pixels.data(), a.pixels.size() * sizeof(float)) != 0);
  }

  TEST_CASE("AOVs: depth, normal, albedo and object id at the image centre") {
    const AnalyticScene analytic;
    Scene scene = analytic.build(41, 41, 4);
    scene.camera.position = {0, 0, 5};
    scene.camera.lookAt = {0, 0, 0};
    scene.render.aovs = {"Z", "N", "albedo", "objectId"};
    const Image image = render(scene);
    REQUIRE(image.channelNames == std::vector<std::string>{"R", "G", "B", "A", "Z", "N.X", "N.Y", "N.Z", "albedo.R",
                                                           "albedo.G", "albedo.B", "objectId"});
    // The centre pixel sees the sphere's front point (0, 0, 1) at depth 4, normal +Z.
    CHECK(image.at(20, 20, 4) == doctest::Approx(4.0).epsilon(1e-3));
    CHECK(image.at(20, 20, 7) == doctest::Approx(1.0).epsilon(1e-3));
    CHECK(image.at(20, 20, 8) == doctest::Approx(0.7));
    CHECK(image.at(20, 20, 11) == 1.0f);
    // A corner sees nothing: infinite depth, id 0, zero alpha.
    CHECK(std::isinf(image.at(0, 0, 4)));
    CHECK(image.at(0, 0, 11) == 0.0f);
    CHECK(image.at(0, 0, 3) == 0.0f);
  }

  TEST_CASE("attribute AOVs and a false-colour material read the mesh's curvature") {
    // A tessellated unit sphere (poles on ±y, so the camera looks at its equator) with curvature.
    PolygonMesh sphere;
    const int rings = 60, segments = 120;
    sphere.positions.push_back({0, 1, 0});
    for (int i = 1; i < rings; ++i)
      for (int j = 0; j < segments; ++j) {
        const double theta = M_PI * i / rings, phi = 2 * M_PI * j / segments;
        sphere.positions.push_back(Vec3f(float(std::sin(theta) * std::sin(phi)), float(std::cos(theta)),
                                         float(std::sin(theta) * std::cos(phi))));
      }
    sphere.positions.push_back({0, -1, 0});
    auto ring = [&](int i, int j) { return uint32_t(1 + (i - 1) * segments + (j % segments)); };
    auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
      sphere.faceSizes.push_back(3);
      sphere.faceIndices.insert(sphere.faceIndices.end(), {a, b, c});
    };
    const uint32_t south = uint32_t(sphere.positions.size() - 1);
    for (int j = 0; j < segments; ++j) tri(0, ring(1, j), ring(1, j + 1));  // outward-facing
    for (int i = 1; i + 1 < rings; ++i)
      for (int j = 0; j < segments; ++j) {
        tri(ring(i, j), ring(i + 1, j), ring(i + 1, j + 1));
        tri(ring(i, j), ring(i + 1, j + 1), ring(i, j + 1));
      }
    for (int j = 0; j < segments; ++j) tri(south, ring(rings - 1, j + 1), ring(rings - 1, j));
    annotateCurvature(sphere, CurvatureOptions{}, "sphere");
    computeVertexNormals(sphere);

    Scene scene;
    scene.render.width = scene.render.height = 21;
    scene.render.spp = 4;
    scene.render.aovs = {"k1", "dir1"};
    scene.camera.position = {0, 0, 5};
    scene.camera.lookAt = {0, 0, 0};
    scene.camera.fovY = 20;
    scene.ambient = Vec3f(1.0f);  // no lights: each pixel is ka = kd, the map's colour
    Material shown;
    shown.visualize = {"k1", Colormap::Sequential, 0.0f, 2.0f, ""};
    scene.materials = {shown};
    Object object;
    object.name = "sphere";
    object.material = 0;
    object.mesh = toTriangleMesh(sphere);
    object.mesh.triangleMaterials.assign(object.mesh.triangleCount(), 0);
    scene.objects = {object};
    const Image image = render(scene);
    REQUIRE(image.channelNames == std::vector<std::string>{"R", "G", "B", "A", "k1", "dir1.X", "dir1.Y", "dir1.Z"});
    // The centre sees (0, 0, 1): k1 = 1 there, and dir1 is tangent (its z is 0; on a sphere every
    // direction is principal, so the vertices' dir1 differ and their average is not unit).
    CHECK(image.at(10, 10, 4) == doctest::Approx(1.0).epsilon(0.01));
    CHECK(std::fabs(image.at(10, 10, 7)) < 0.02f);
    // k1 = 1 is the middle of [0, 2]: the sequential map's centre colour.
    const Vec3f expected = colormapColour(Colormap::Sequential, 0.5f);
    for (int c = 0; c < 3; ++c) CHECK(image.at(10, 10, c) == doctest::Approx(expected[c]).epsilon(0.02));
    // A corner misses the sphere: no attribute there.
    CHECK(image.at(0, 0, 4) == 0.0f);
  }

  TEST_CASE("the colour maps pass through their published end and middle colours") {
    auto srgb = [](Colormap map, float t) {
      const Vec3f c = colormapColour(map, t);
      return Vec3f(srgbFromLinear(c.x) * 255, srgbFromLinear(c.y) * 255, srgbFromLinear(c.z) * 255);
    };
    const Vec3f blue = srgb(Colormap::Diverging, 0), grey = srgb(Colormap::Diverging, 0.5f), red = srgb(Colormap::Diverging, 1);
    CHECK(blue.x == doctest::Approx(59).epsilon(0.01));
    CHECK(blue.z == doctest::Approx(192).epsilon(0.01));
    CHECK(grey.x == doctest::Approx(221).epsilon(0.01));
    CHECK(grey.y == doctest::Approx(221).epsilon(0.01));
    CHECK(red.x == doctest::Approx(180).epsilon(0.01));
    CHECK(srgb(Colormap::Sequential, 1).y == doctest::Approx(231).epsilon(0.01));
    CHECK(srgb(Colormap::Sequential, -3).x == doctest::Approx(68).epsilon(0.01));  // clamped
    CHECK(srgb(Colormap::Sequential, NAN).x == doctest::Approx(68).epsilon(0.01));
  }

  TEST_CASE("no shadow acne on a lit plane, far from the origin and at small scale") {
    for (double scale : {1e-3, 1.0, 1e3}) {
      for (double offset : {0.0, 1e4}) {
        Scene s;
        s.render.width = 32;
        s.render.height = 32;
        s.render.spp = 4;
        const Vec3f centre(float(offset), float(offset * 0.5), float(-offset));
        s.camera.position = centre + Vec3f(0, float(2 * scale), float(0.5 * scale));
        s.camera.lookAt = centre;
        s.camera.fovY = 30;
        Material m;
        m.kd = Vec3f(1.0f);
        s.materials = {m};
        Light sun;
        sun.type = LightType::Directional;
        sun.direction = normalize(Vec3f(-0.3f, -1, -0.2f));
        sun.intensity = Vec3f(1.0f);
        s.lights = {sun};
        Object plane;
        plane.name = "plane";
        plane.mesh = toTriangleMesh(makePlane(float(20 * scale)));
        for (Vec3f& p : plane.mesh.positions) p += centre;
        plane.mesh.triangleMaterials.assign(2, 0);
        s.objects.push_back(std::move(plane));
        const Image image = render(s);
        const double expected = -sun.direction.y;  // kd · N·L · I
        CAPTURE(scale);
        CAPTURE(offset);
        int acne = 0;
        for (int y = 0; y < 32; ++y)
          for (int x = 0; x < 32; ++x) acne += std::fabs(image.at(x, y, 0) - expected) > 1e-4;
        CHECK(acne == 0);
      }
    }
  }
}

namespace {

using geri::detail::Vec3d;

// A glass unit sphere at the origin (transparent, ior 1.5, no Phong terms) in front of an emissive
// board on the plane z = −3, no lights: every pixel is a Whitted tree of Fresnel-weighted
// reflections and Snell refractions, traced here in double precision to the same depth. The
// board's squares glow in a fine two-way colour ramp, so every ray's colour says where it landed,
// while weak paths (internal reflections), whose images are strongly distorted, cross only small
// colour steps.
struct GlassScene {
  double ior = 1.5;
  int maxDepth = 5;
  double cell = 0.25, half = 8;  // the board's squares and half-extent
  Vec3f background{0.05f, 0.05f, 0.05f};

  int squares() const { return int(2 * half / cell); }
  Vec3f glow(int i, int j) const {
    const float n = float(squares() - 1);
    return {0.2f + 1.8f * float(i) / n, 0.2f + 1.8f * float(j) / n, 1.0f};
  }

  Scene build(int width, int height, int spp) const {
    Scene s;
    s.render.width = width;
    s.render.height = height;
    s.render.spp = spp;
    s.render.maxDepth = maxDepth;
    s.camera.position = {0.3f, 0.2f, 5};
    s.camera.lookAt = {0, 0, 0};
    s.camera.fovY = 30;
    s.background = background;
    Material glass;
    glass.kd = glass.ka = Vec3f(0.0f);
    glass.transparency = Vec3f(1.0f);
    glass.ior = float(ior);
    s.materials = {glass};
    Object sphere;
    sphere.name = "glass";
    sphere.kind = ShapeKind::Sphere;
    sphere.material = 0;
    Object board;
    board.name = "board";
    board.material = 1;
    const int n = squares();
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) board.mesh.positions.push_back({float(-half + i * cell), float(-half + j * cell), -3.0f});
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const uint32_t v = uint32_t(j * (n + 1) + i), up = uint32_t(n + 1);
        board.mesh.triangles.insert(board.mesh.triangles.end(), {v, v + 1, v + up + 1, v, v + up + 1, v + up});
        Material m;
        m.kd = m.ka = Vec3f(0.0f);
        m.emission = glow(i, j);
        const int index = int(s.materials.size());
        s.materials.push_back(m);
        board.mesh.triangleMaterials.insert(board.mesh.triangleMaterials.end(), {index, index});
      }
    s.objects.push_back(sphere);
    s.objects.push_back(std::move(board));
    return s;
  }

  // Radiance along a ray; `path` records what the rays of weight > 0.1 met (sphere, board or
  // nothing), the discontinuities that decide whether a pixel is smooth.
  Vec3d radiance(const Vec3d& o, const Vec3d& unnormalized, int depth, long& path, double weight = 1) const {
    const Vec3d d = unnormalized * (1 / length(unnormalized));
    const double b = dot(o, d), c = dot(o, o) - 1, disc = b * b - c;
    double t = INFINITY;
    if (disc >= 0) {
      const double r = std::sqrt(disc);
      if (-b - r > 1e-6) t = -b - r;
      else if (-b + r > 1e-6) t = -b + r;
    }
    const bool strong = weight > 0.1;
    if (std::isinf(t)) {  // the board, or nothing
      const double s = d.z < 0 ? (-3 - o.z) / d.z : -1;
      const double x = o.x + s * d.x, y = o.y + s * d.y;
      if (s < 0 || std::fabs(x) >= half || std::fabs(y) >= half) {
        if (strong) path = path * 4 + 1;
        return Vec3d(background);
      }
      if (strong) path = path * 4 + 2;
      return Vec3d(glow(int(std::floor((x + half) / cell)), int(std::floor((y + half) / cell))));
    }
    if (strong) path = path * 4 + 3;
    if (depth >= maxDepth) return Vec3d(0, 0, 0);
    Vec3d p = o + d * t;
    p = p * (1 / length(p));  // on the sphere exactly, so the next ray starts on it
    Vec3d n = p;  // outward
    const bool entering = dot(d, n) < 0;
    if (!entering) n = n * -1.0;
    const double cosI = -dot(d, n), eta = entering ? 1 / ior : ior;
    const double sin2T = eta * eta * (1 - cosI * cosI);
    double fresnel = 1;
    Vec3d refracted;
    if (sin2T < 1) {
      const double cosT = std::sqrt(1 - sin2T);
      refracted = d * eta + n * (eta * cosI - cosT);
      const double r0 = (ior - 1) * (ior - 1) / ((ior + 1) * (ior + 1)), m = 1 - (eta <= 1 ? cosI : cosT);
      fresnel = r0 + (1 - r0) * m * m * m * m * m;
    }
    const Vec3d reflected = d + n * (2 * cosI);
    Vec3d out = radiance(p, reflected, depth + 1, path, weight * fresnel) * fresnel;
    if (fresnel < 1) out = out + radiance(p, refracted, depth + 1, path, weight * (1 - fresnel)) * (1 - fresnel);
    return out;
  }
};

}  // namespace

TEST_SUITE("render_analytic") {
  TEST_CASE("a glass sphere refracts a checkerboard as Snell's law and Schlick's Fresnel predict") {
    const int width = 64, height = 48, spp = 64;
    const GlassScene glass;
    const Scene scene = glass.build(width, height, spp);
    const Image image = render(scene);
    const PerspectiveCamera camera(scene.camera, width, height);
    constexpr int kGrid = 8;
    int smooth = 0, throughGlass = 0;
    double maxSmoothError = 0;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        Vec3d expected(0, 0, 0);
        long firstPath = 0;
        bool same = true, glassHit = false;
        // The mean over the pixel's square from its kGrid² cell centres; smooth if every ray of
        // the (kGrid + 1)² lattice through the cells' corners, the pixel's edges included, ends on
        // the same squares.
        for (int j = 0; j <= kGrid; ++j)
          for (int i = 0; i <= kGrid; ++i) {
            Vec3f o, d;
            camera.generateRay(x + float(i) / kGrid, y + float(j) / kGrid, o, d);
            long path = 1;
            glass.radiance(Vec3d(o), Vec3d(d), 0, path);
            if (i == 0 && j == 0) firstPath = path;
            same = same && path == firstPath;
            if (i == kGrid || j == kGrid) continue;
            camera.generateRay(x + (i + 0.5f) / kGrid, y + (j + 0.5f) / kGrid, o, d);
            const Vec3d od(o), dd(d);
            const double b = dot(od, dd);
            glassHit = glassHit || b * b - (dot(od, od) - 1) >= 0;
            long ignored = 1;
            expected = expected + glass.radiance(od, dd, 0, ignored) * (1.0 / (kGrid * kGrid));
          }
        if (!same) continue;
        ++smooth;
        if (glassHit) ++throughGlass;
        double error = 0;
        const double want[3] = {expected.x, expected.y, expected.z};
        for (int c = 0; c < 3; ++c) error = std::max(error, std::fabs(image.at(x, y, c) - want[c]));
        maxSmoothError = std::max(maxSmoothError, error / std::max({0.2, want[0], want[1], want[2]}));
      }
    MESSAGE("smooth pixels " << smooth << ", through the glass " << throughGlass << ", worst relative error "
                             << maxSmoothError);
    CHECK(throughGlass > 150);  // the refracted, magnified squares inside the silhouette
    CHECK(smooth > width * height / 3);
    // A wrong index, a missing Fresnel factor (8 % at normal incidence through two surfaces) or a
    // mis-bent ray moves these by far more.
    CHECK(maxSmoothError < 1e-2);
  }

  TEST_CASE("shadow rays through transparent and partly opaque surfaces are attenuated, not blocked") {
    // A point on the plane y = −1 under a directional light straight down, behind a horizontal
    // square at y = 0 that the camera sees past: its direct light is scaled by
    // (1 − opacity) + opacity·transparency of the square.
    auto centre = [](float opacity, Vec3f transparency) {
      Scene s;
      s.render.width = 9;
      s.render.height = 9;
      s.render.spp = 4;
      s.camera.position = {0, 0.5f, 6};
      s.camera.lookAt = {0, -1, 0};
      s.camera.fovY = 10;
      Material floor, veil;
      floor.kd = floor.ka = Vec3f(0.5f);
      veil.kd = veil.ka = Vec3f(0.0f);
      veil.opacity = opacity;
      veil.transparency = transparency;
      s.materials = {floor, veil};
      s.ambient = Vec3f(0.1f);
      Light l;
      l.type = LightType::Directional;
      l.direction = {0, -1, 0};
      l.intensity = Vec3f(1.0f);
      s.lights = {l};
      Object plane, square;
      plane.mesh = toTriangleMesh(makePlane(20));
      for (Vec3f& p : plane.mesh.positions) p.y -= 1;
      plane.mesh.triangleMaterials.assign(plane.mesh.triangleCount(), 0);
      plane.material = 0;
      square.mesh = toTriangleMesh(makePlane(2));
      square.mesh.triangleMaterials.assign(square.mesh.triangleCount(), 1);
      square.material = 1;
      s.objects.push_back(std::move(plane));
      s.objects.push_back(std::move(square));
      const Image image = render(s);
      return Vec3f(image.at(4, 4, 0), image.at(4, 4, 1), image.at(4, 4, 2));
    };
    const float ambient = 0.1f * 0.5f, direct = 0.5f;  // ka·I_A and kd·(N·L)·I_L
    const Vec3f opaque = centre(1, Vec3f(0.0f));
    CHECK(opaque.x == doctest::Approx(ambient).epsilon(1e-4));
    const Vec3f veiled = centre(0.4f, Vec3f(0.0f));
    CHECK(veiled.x == doctest::Approx(ambient + 0.6f * direct).epsilon(1e-4));
    const Vec3f tinted = centre(1, Vec3f(0.25f, 0.5f, 1.0f));
    CHECK(tinted.x == doctest::Approx(ambient + 0.25f * direct).epsilon(1e-4));
    CHECK(tinted.y == doctest::Approx(ambient + 0.5f * direct).epsilon(1e-4));
    CHECK(tinted.z == doctest::Approx(ambient + direct).epsilon(1e-4));
  }
}

TEST_SUITE("render_analytic") {
  TEST_CASE("depth of field: the focal plane stays sharp, a farther point blurs to its circle of confusion") {
    // Thin lens of aperture radius a focused at distance f: a point at depth z spreads over a disc
    // of radius a·|z − f|/z on the plane of focus. Two emissive spheres of radius 0.05: A at the
    // focus distance, B twice as far. Each image is a uniform disc (the sphere's silhouette)
    // convolved with the circle of confusion, so second moments add:
    // E[r²] = ρ²/2 + R²/2 + 1/6 (ρ the silhouette's radius, R the blur's, 1/6 the pixels' own).
    const int size = 96;
    const float aperture = 0.1f, focus = 5, fov = 10;
    Scene s;
    s.render.width = s.render.height = size;
    s.render.spp = 256;
    s.camera.position = {0, 0, 0};
    s.camera.lookAt = {0, 0, -1};
    s.camera.fovY = fov;
    s.camera.apertureRadius = aperture;
    s.camera.focusDistance = focus;
    Material glow;
    glow.kd = glow.ka = Vec3f(0.0f);
    glow.emission = Vec3f(1.0f);
    s.materials = {glow};
    const float depths[2] = {focus, 2 * focus}, offsets[2] = {-0.2f, 0.2f}, radius = 0.05f;
    for (int i = 0; i < 2; ++i) {
      Object o;
      o.kind = ShapeKind::Sphere;
      o.radius = radius;
      o.material = 0;
      o.worldFromObject = Transform::translate({offsets[i] * depths[i] / focus, 0, -depths[i]});
      s.objects.push_back(o);
    }
    const Image image = render(s);
    const double pixelsPerUnit = size / (2 * focus * std::tan(fov * M_PI / 360));  // on the plane of focus
    for (int i = 0; i < 2; ++i) {
      CAPTURE(i);
      double weight = 0, mx = 0, my = 0, m2 = 0;
      for (int y = 0; y < size; ++y)
        for (int x = i == 0 ? 0 : size / 2; x < (i == 0 ? size / 2 : size); ++x) {
          const double w = image.at(x, y, 0);
          weight += w;
          mx += w * (x + 0.5);
          my += w * (y + 0.5);
          m2 += w * ((x + 0.5) * (x + 0.5) + (y + 0.5) * (y + 0.5));
        }
      REQUIRE(weight > 0);
      mx /= weight;
      my /= weight;
      const double spread = m2 / weight - mx * mx - my * my;  // E[r²] about the centroid
      const double silhouette = std::tan(std::asin(radius / depths[i])) * focus * pixelsPerUnit;
      const double blur2 = 2 * (spread - 1.0 / 6) - silhouette * silhouette;
      const double measured = std::sqrt(std::max(0.0, blur2));
      const double predicted = aperture * std::fabs(depths[i] - focus) / depths[i] * pixelsPerUnit;
      MESSAGE("sphere " << i << ": blur radius " << measured << " px, thin lens predicts " << predicted);
      // Where the centre lands: the pinhole projection of the sphere's centre.
      CHECK(mx == doctest::Approx(size / 2 + offsets[i] * pixelsPerUnit).epsilon(0.01));
      if (i == 0) CHECK(measured < 0.8);
      else CHECK(measured == doctest::Approx(predicted).epsilon(0.03));
    }
  }
}

TEST_SUITE("render_analytic") {
  TEST_CASE("a quad light's penumbra has the geometric width and profile") {
    // A square light of side w at height H, radiance L, facing down; an opaque half-plane x < 0 at
    // height h; the floor y = 0 (K_D only). Seen from a floor point, the edge hides the part of
    // the light with x_light < −x·(H − h)/h, so the penumbra spans |x| < W/2, W = w·h/(H − h), and
    // its profile is kd·∫ L cos θ cos θ'/r² over the visible part, integrated here numerically.
    const double w = 1, H = 3, h = 1, L = 4, kd = 0.5, W = w * h / (H - h);
    Scene s;
    s.render.width = 160;
    s.render.height = 8;
    s.render.spp = 16;
    s.render.lightSamples = 64;
    s.camera.position = {0, 0.6f, 0};  // between the floor and the occluder, looking down
    s.camera.lookAt = {0, 0, 0};
    s.camera.up = {0, 0, -1};
    s.camera.fovY = 10;
    Material floor, wall;
    floor.kd = Vec3f(float(kd));
    floor.ka = Vec3f(0.0f);
    wall.kd = wall.ka = Vec3f(0.0f);
    s.materials = {floor, wall};
    Light quad;
    quad.type = LightType::Quad;
    quad.corner = {float(-w / 2), float(H), float(-w / 2)};
    quad.edge1 = {float(w), 0, 0};
    quad.edge2 = {0, 0, float(w)};  // edge1 × edge2 points down
    quad.intensity = Vec3f(float(L));
    s.lights = {quad};
    Object ground, occluder;
    ground.mesh = toTriangleMesh(makePlane(40));
    ground.mesh.triangleMaterials.assign(ground.mesh.triangleCount(), 0);
    ground.material = 0;
    occluder.mesh = toTriangleMesh(makePlane(20));
    for (Vec3f& p : occluder.mesh.positions) p = p + Vec3f(-10, float(h), 0);
    occluder.mesh.triangleMaterials.assign(occluder.mesh.triangleCount(), 1);
    occluder.material = 1;
    s.objects.push_back(std::move(ground));
    s.objects.push_back(std::move(occluder));
    const Image image = render(s);

    auto expected = [&](double x, double z) {
      const double visibleFrom = std::max(-w / 2, -x * (H - h) / h);
      if (visibleFrom >= w / 2) return 0.0;
      constexpr int kX = 200, kZ = 200;
      const double dx = (w / 2 - visibleFrom) / kX, dz = w / kZ;
      double sum = 0;
      for (int j = 0; j < kZ; ++j)
        for (int i = 0; i < kX; ++i) {
          const double xl = visibleFrom + (i + 0.5) * dx, zl = -w / 2 + (j + 0.5) * dz;
          const double r2 = (xl - x) * (xl - x) + H * H + (zl - z) * (zl - z);
          sum += L * (H * H / r2) / r2 * dx * dz;  // cos θ = cos θ' = H / r
        }
      return kd * sum;
    };
    const PerspectiveCamera camera(s.camera, s.render.width, s.render.height);
    const double full = expected(W / 2, 0);  // fully lit, at the penumbra's edge
    int umbra = 0, penumbra = 0, lit = 0;
    double worstUmbra = 0, worstPenumbra = 0, worstLit = 0;
    const int y = 4;
    for (int x = 0; x < s.render.width; ++x) {
      Vec3f o, d;
      camera.generateRay(x + 0.5f, y + 0.5f, o, d);
      const double t = -o.y / d.y, px = o.x + t * d.x, pz = o.z + t * d.z;
      const double pixel = camera.position().y * 2 * std::tan(10 * M_PI / 360) / s.render.height;  // floor width of a pixel
      const double got = image.at(x, y, 0), want = expected(px, pz);
      if (px < -W / 2 - 2 * pixel) {
        ++umbra;
        worstUmbra = std::max(worstUmbra, got / full);
      } else if (px > W / 2 + 2 * pixel) {
        ++lit;
        worstLit = std::max(worstLit, std::fabs(got - want) / want);
      } else if (std::fabs(px) < W / 2 - 2 * pixel) {
        ++penumbra;
        worstPenumbra = std::max(worstPenumbra, std::fabs(got - want) / full);
      }
    }
    MESSAGE("umbra " << umbra << " px (worst " << worstUmbra << " of full), penumbra " << penumbra << " px (worst "
                     << worstPenumbra << "), lit " << lit << " px (worst " << worstLit << ")");
    CHECK(umbra > 20);
    CHECK(penumbra > 20);
    CHECK(lit > 20);
    CHECK(worstUmbra == 0);  // no light leaks past an opaque edge
    CHECK(worstLit < 2e-3);
    CHECK(worstPenumbra < 0.01);
  }
}

TEST_SUITE("render_analytic") {
  TEST_CASE("area lights are seen by the camera and in mirrors, from their emitting side only") {
    // Camera at z = 5 looking at the origin, fov_y 30°, 100 × 100: a length x at depth D spans
    // x·50 / (D·tan 15°) pixels.
    const double L = 3, pixelsPerUnitAt1 = 50 / std::tan(15 * M_PI / 180);
    const Vec3f background(0.1f, 0.2f, 0.3f);
    auto base = [&] {
      Scene s;
      s.render.width = s.render.height = 100;
      s.render.spp = 16;
      s.camera.position = {0, 0, 5};
      s.camera.lookAt = {0, 0, 0};
      s.camera.fovY = 30;
      s.background = background;
      s.ambient = Vec3f(0.0f);
      return s;
    };
    // The light's area in pixels, from the pixels' share of L over the background.
    auto coveredPixels = [&](const Image& image) {
      double sum = 0;
      for (int y = 0; y < 100; ++y)
        for (int x = 0; x < 100; ++x) sum += (image.at(x, y, 0) - background.x) / (L - background.x);
      return sum;
    };
    Light quad;
    quad.type = LightType::Quad;
    quad.corner = {-0.5f, -0.5f, 0};
    quad.edge1 = {1, 0, 0};
    quad.edge2 = {0, 1, 0};  // emits towards +z, the camera
    quad.intensity = Vec3f(float(L));

    Scene s = base();
    s.lights = {quad};
    Image image = render(s);
    CHECK(image.at(50, 50, 0) == doctest::Approx(L));
    CHECK(image.at(50, 50, 3) == 1.0f);  // the light covers its pixels
    CHECK(image.at(5, 5, 2) == doctest::Approx(background.z));
    const double side = 1.0 / 5 * pixelsPerUnitAt1;
    CHECK(coveredPixels(image) == doctest::Approx(side * side).epsilon(0.01));

    // From behind, a quad light is not there.
    std::swap(s.lights[0].edge1, s.lights[0].edge2);
    image = render(s);
    CHECK(std::fabs(coveredPixels(image)) < 1e-3);

    // A sphere light: a disc of angular radius asin(r / D).
    Light sphere;
    sphere.type = LightType::Sphere;
    sphere.position = {0, 0, 0};
    sphere.radius = 0.5f;
    sphere.intensity = Vec3f(float(L));
    s.lights = {sphere};
    image = render(s);
    const double rho = std::tan(std::asin(0.5 / 5)) * pixelsPerUnitAt1;
    CHECK(coveredPixels(image) == doctest::Approx(M_PI * rho * rho).epsilon(0.01));

    // An object in front hides it.
    Material black;
    black.kd = black.ka = Vec3f(0.0f);
    s.materials = {black};
    Object box;
    box.mesh = toTriangleMesh(makeBox(Vec3f(0.2f)));
    for (Vec3f& p : box.mesh.positions) p.z += 2;
    box.mesh.triangleMaterials.assign(box.mesh.triangleCount(), 0);
    box.material = 0;
    s.objects = {box};
    image = render(s);
    CHECK(image.at(50, 50, 0) == 0.0f);

    // A half-silvered mirror at z = 0 sees a large quad light behind the camera: 0.5·L.
    Scene m = base();
    Material mirror;
    mirror.kd = mirror.ka = mirror.ks = Vec3f(0.0f);
    mirror.reflectivity = Vec3f(0.5f);
    m.materials = {mirror};
    Object plane;
    plane.mesh.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
    plane.mesh.triangles = {0, 1, 2, 0, 2, 3};
    plane.mesh.triangleMaterials = {0, 0};
    plane.material = 0;
    m.objects = {plane};
    Light behind = quad;
    behind.corner = {-10, -10, 10};
    behind.edge1 = {0, 20, 0};
    behind.edge2 = {20, 0, 0};  // emits towards −z, the mirror
    m.lights = {behind};
    image = render(m);
    CHECK(image.at(50, 50, 0) == doctest::Approx(0.5 * L));
  }
}

TEST_SUITE("render_analytic") {
  TEST_CASE("an emissive object lit as an \"object\" light gives the irradiance of its closed form") {
    // The floor point below an emitter at height H, seen by the centre pixel: Phong's diffuse term
    // is kd·E with E = ∫ L cos θ cos θ' / r² dA = π·L·F. A square of side w centred above the
    // point: four corner rectangles, each F = (1/2π)[X/√(1+X²)·atan(Y/√(1+X²)) + Y/√(1+Y²)·atan(X/√(1+Y²))]
    // with X = Y = (w/2)/H. A sphere of radius r whose centre is d above: E = π·L·(r/d)².
    const double L = 2, kd = 0.5, H = 1.5, w = 1, r = 0.3;
    auto base = [&] {
      Scene s;
      s.render.width = s.render.height = 101;
      s.render.spp = 16;
      s.render.lightSamples = 64;
      s.camera.position = {0, 0.8f, 2.5f};
      s.camera.lookAt = {0, 0, 0};
      s.camera.fovY = 20;
      s.ambient = Vec3f(0.0f);
      Material floor, glow;
      floor.kd = Vec3f(float(kd));
      floor.ka = floor.ks = Vec3f(0.0f);
      glow.kd = glow.ka = glow.ks = Vec3f(0.0f);
      glow.emission = Vec3f(float(L));
      s.materials = {floor, glow};
      Object ground;
      ground.name = "floor";
      ground.mesh = toTriangleMesh(makePlane(40));
      ground.mesh.triangleMaterials.assign(ground.mesh.triangleCount(), 0);
      ground.material = 0;
      s.objects.push_back(std::move(ground));
      Light light;
      light.type = LightType::Object;
      light.object = 1;
      s.lights = {light};
      return s;
    };

    Scene square = base();
    Object panel;
    panel.name = "panel";
    const float h = float(w / 2);
    panel.mesh.positions = {{-h, float(H), -h}, {h, float(H), -h}, {h, float(H), h}, {-h, float(H), h}};
    panel.mesh.triangles = {0, 1, 2, 0, 2, 3};
    panel.mesh.triangleMaterials = {1, 1};
    panel.material = 1;
    square.objects.push_back(panel);
    const double X = (w / 2) / H;
    const double corner = (X / std::sqrt(1 + X * X) * std::atan(X / std::sqrt(1 + X * X))) * 2 / (2 * M_PI);
    const double expectedSquare = kd * M_PI * L * 4 * corner;
    const double gotSquare = render(square).at(50, 50, 0);
    MESSAGE("square emitter: " << gotSquare << " against " << expectedSquare);
    CHECK(gotSquare == doctest::Approx(expectedSquare).epsilon(0.005));

    Scene ball = base();
    Object bulb;
    bulb.name = "bulb";
    bulb.kind = ShapeKind::Sphere;
    bulb.radius = float(r);
    bulb.material = 1;
    bulb.worldFromObject = Transform::translate(Vec3f(0, float(H), 0));
    ball.objects.push_back(bulb);
    const double expectedBall = kd * M_PI * L * (r / H) * (r / H);
    const double gotBall = render(ball).at(50, 50, 0);
    MESSAGE("sphere emitter: " << gotBall << " against " << expectedBall);
    CHECK(gotBall == doctest::Approx(expectedBall).epsilon(0.005));

    // Without the light entry the emitter only shows itself: the floor stays dark.
    square.lights.clear();
    CHECK(render(square).at(50, 50, 0) == 0.0f);
  }
}
