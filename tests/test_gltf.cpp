// glTF includes (scene/src/gltf_import.cpp) against closed forms: node hierarchies, animation
// samplers, cameras, punctual lights, materials and textures, ignored features and malformed
// files. The fixtures are in tests/data/gltf, written by make_fixtures.py there; the values they
// hold are restated here and every expectation is computed here from them.
#include "geri/core/error.h"
#include "geri/scene/frame.h"
#include "geri/scene/load_scene.h"
#include "scratch_dir.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>

using namespace geri;
using geri::test::ScratchDir;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;
// Positions go through float vertices and double transforms: a few float ulps at unit scale.
constexpr float kTolerance = 1e-5f;

std::string fixture(const std::string& name) { return std::string(GERI_TEST_DATA_DIR) + "/gltf/" + name; }

// The scene file the includes are read from; it need not exist (the text is given).
const std::string kSceneFile = fixture("scene.json");

Scene loadInclude(const std::string& file, const std::string& options = "") {
  return loadSceneFromText(R"({"include": {"file": ")" + file + "\"" + options + "}}", kSceneFile);
}

std::string includeError(const std::string& file, const std::string& options = "") {
  try {
    loadInclude(file, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

size_t objectIndex(const Scene& scene, const std::string& name) {
  for (size_t i = 0; i < scene.objects.size(); ++i)
    if (scene.objects[i].name == name) return i;
  FAIL("no object named " << name);
  return 0;
}

Vec3f placed(const Scene& scene, const std::string& object, double t, const Vec3f& p) {
  return frameState(scene, t).worldFromObject[objectIndex(scene, object)].applyToPoint(p);
}

void checkNear(const Vec3f& actual, const Vec3f& expected, float tolerance = kTolerance) {
  INFO("actual (" << actual.x << ", " << actual.y << ", " << actual.z << "), expected (" << expected.x << ", "
                  << expected.y << ", " << expected.z << ")");
  CHECK(length(actual - expected) <= tolerance);
}

bool meshHasPosition(const TriangleMesh& mesh, const Vec3f& p) {
  for (const Vec3f& q : mesh.positions)
    if (length(q - p) <= kTolerance) return true;
  return false;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

size_t warningsContaining(const Scene& scene, const std::string& text) {
  size_t n = 0;
  for (const std::string& w : scene.warnings) n += w.find(text) != std::string::npos;
  return n;
}

// Rotation by `radians` about +z.
Vec3f aboutZ(const Vec3f& p, double radians) {
  const float c = float(std::cos(radians)), s = float(std::sin(radians));
  return Vec3f(c * p.x - s * p.y, s * p.x + c * p.y, p.z);
}

// Embedded images are cached under $XDG_CACHE_HOME: pointed at a scratch folder for the test.
class CacheHome {
 public:
  explicit CacheHome(const std::string& dir) {
    if (const char* old = std::getenv("XDG_CACHE_HOME")) old_ = old;
    ::setenv("XDG_CACHE_HOME", dir.c_str(), 1);
  }
  ~CacheHome() {
    if (old_) ::setenv("XDG_CACHE_HOME", old_->c_str(), 1);
    else ::unsetenv("XDG_CACHE_HOME");
  }

 private:
  std::optional<std::string> old_;
};

}  // namespace

TEST_SUITE("gltf") {
  TEST_CASE("a parent translation and a child rotation compose down the hierarchy") {
    const Scene scene = loadInclude(fixture("hierarchy.gltf"));
    // Child: a quarter turn about z under Parent's translation (1, 2, 3).
    const Vec3f parent(1, 2, 3);
    const size_t child = objectIndex(scene, "Child/0");
    CHECK_FALSE(scene.objects[child].moves());
    CHECK(scene.objects[child].placement.layers.size() == 3);  // include, Parent, Child
    for (const Vec3f& p : {Vec3f(0, 0, 0), Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0.3f, -2, 4)})
      checkNear(scene.objects[child].worldFromObject.applyToPoint(p), parent + aboutZ(p, kPi / 2));
    // A still mesh is baked into world space.
    CHECK(meshHasPosition(scene.objects[child].mesh, Vec3f(1, 3, 3)));
    CHECK(meshHasPosition(scene.objects[child].mesh, Vec3f(0, 2, 3)));

    // Matrix: scale 2 then translate (0, 0, −5); its triangle strip of 4 vertices is 2 triangles.
    const Object& matrix = scene.objects[objectIndex(scene, "Matrix/0")];
    CHECK(matrix.mesh.triangleCount() == 2);
    checkNear(matrix.worldFromObject.applyToPoint(Vec3f(1, 1, 0)), Vec3f(2, 2, -5));
    CHECK(meshHasPosition(matrix.mesh, Vec3f(2, 2, -5)));
    CHECK(scene.warnings.empty());
  }

  TEST_CASE("the include's own transform is outermost") {
    const Scene scene = loadInclude(fixture("hierarchy.gltf"), R"(, "transform": {"translate": [0, 0, 10]})");
    checkNear(placed(scene, "Child/0", 0, Vec3f(1, 0, 0)), Vec3f(1, 3, 13));
  }

  TEST_CASE("LINEAR, STEP and CUBICSPLINE samplers, held outside their keys") {
    const Scene scene = loadInclude(fixture("animated.gltf"));
    CHECK(scene.animated());
    // Mover: translation (0,0,0) → (2,0,0) over [0.5, 1.5]; rotation 0 → 90° about z over [0, 1];
    // scale 1, then 2 from t = 1. World point = T + R(S·p).
    const auto mover = [](double t, const Vec3f& p) {
      const double u = std::clamp((t - 0.5) / 1.0, 0.0, 1.0);
      const Vec3f translation(float(2 * u), 0, 0);
      const double angle = std::clamp(t, 0.0, 1.0) * kPi / 2;
      const float scale = t >= 1 ? 2.0f : 1.0f;
      return translation + aboutZ(p * scale, angle);
    };
    const Vec3f p(1, 0, 0);
    for (double t : {-1.0, 0.0, 0.25, 0.5, 0.75, 0.999, 1.0, 1.25, 1.5, 3.0}) {
      INFO("t = " << t);
      checkNear(placed(scene, "Mover/0", t, p), mover(t, p));
    }
    // The quarter turn's midpoint is the 45° rotation, and before the translation keys start.
    checkNear(placed(scene, "Mover/0", 0.5, p), Vec3f(float(std::sqrt(0.5)), float(std::sqrt(0.5)), 0));

    // Spline: Hermite from v0 = (0,0,0) leaving with b0 = (1,0,0) to v1 = (1,1,0) arriving with
    // a1 = (0,3,0) over [0, 2] (tangents per second, times the segment's length), under scale 2.
    const auto spline = [](double t) {
      const double h = 2, s = std::clamp(t / h, 0.0, 1.0), s2 = s * s, s3 = s2 * s;
      const double h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
      const double x = h10 * h * 1 + h01 * 1, y = h01 * 1 + h11 * h * 3;
      return Vec3f(float(x), float(y), 0);
    };
    for (double t : {-0.5, 0.0, 0.3, 1.0, 1.7, 2.0, 4.0}) {
      INFO("t = " << t);
      checkNear(placed(scene, "Spline/0", t, Vec3f(0, 0, 0)), spline(t));
      // The still scale of the node stays under the animated translation.
      checkNear(placed(scene, "Spline/0", t, Vec3f(1, 0, 0)), spline(t) + Vec3f(2, 0, 0));
    }
  }

  TEST_CASE("a CUBICSPLINE rotation is a Hermite spline on the quaternion's components, normalised") {
    const Scene scene = loadInclude(fixture("animated.gltf"));
    // From q0 = 1 to q1 = cos 45° + k sin 45° with zero tangents: q(s) = h00·q0 + h01·q1, a turn
    // about z by 2·atan2(h01 sin 45°, h00 + h01 cos 45°).
    for (double t : {-1.0, 0.0, 0.25, 0.5, 0.8, 1.0, 2.0}) {
      const double s = std::clamp(t, 0.0, 1.0), s2 = s * s, s3 = s2 * s;
      const double h00 = 2 * s3 - 3 * s2 + 1, h01 = -2 * s3 + 3 * s2, c = std::sqrt(0.5);
      const double angle = 2 * std::atan2(h01 * c, h00 + h01 * c);
      INFO("t = " << t);
      checkNear(placed(scene, "Twister/0", t, Vec3f(1, 0, 0)), aboutZ(Vec3f(1, 0, 0), angle));
    }
    checkNear(placed(scene, "Twister/0", 0.5, Vec3f(1, 0, 0)), aboutZ(Vec3f(1, 0, 0), kPi / 4));  // by symmetry
  }

  TEST_CASE("a camera chosen by name or by index; a wrong one is refused with the choices") {
    const Scene byName = loadInclude(fixture("cameras_lights.gltf"), R"(, "camera": "Cam")");
    checkNear(byName.camera.position, Vec3f(0, 1, 5));
    checkNear(byName.camera.lookAt, Vec3f(0, 1, 4));
    checkNear(byName.camera.up, Vec3f(0, 1, 0));
    CHECK(byName.camera.fovY == doctest::Approx(0.8 * 180 / kPi).epsilon(1e-6));
    // The camera node's translation runs from (0,1,5) to (0,1,3) over [0, 1].
    checkNear(frameState(byName, 0.5).camera.position, Vec3f(0, 1, 4));
    checkNear(frameState(byName, 1).camera.position, Vec3f(0, 1, 3));
    CHECK(warningsContaining(byName, "orthographic cameras (1)") == 1);

    // Side: at (5, 0, 0) turned a quarter about +y, so its −z looks along world −x.
    const Scene byIndex = loadInclude(fixture("cameras_lights.gltf"), R"(, "camera": 1)");
    checkNear(byIndex.camera.position, Vec3f(5, 0, 0));
    checkNear(byIndex.camera.lookAt, Vec3f(4, 0, 0));
    CHECK(byIndex.camera.fovY == doctest::Approx(0.5 * 180 / kPi).epsilon(1e-6));

    const std::string wrong = includeError(fixture("cameras_lights.gltf"), R"(, "camera": "Camm")");
    CHECK(wrong.find("no camera named \"Camm\"") != std::string::npos);
    CHECK(wrong.find("did you mean \"Cam\"") != std::string::npos);
    CHECK(wrong.find("\"Cam\", \"Side\", \"Ortho\"") != std::string::npos);
    CHECK(includeError(fixture("cameras_lights.gltf"), R"(, "camera": 2)").find("orthographic") != std::string::npos);
    CHECK(includeError(fixture("cameras_lights.gltf"), R"(, "camera": 7)").find("has 3 cameras") != std::string::npos);
  }

  TEST_CASE("KHR_lights_punctual point and spot lights, scaled by light_scale") {
    const Scene scene = loadInclude(fixture("cameras_lights.gltf"), R"(, "light_scale": 0.5)");
    REQUIRE(scene.lights.size() == 2);
    REQUIRE(scene.lightMotions.size() == 2);
    const Light& point = scene.lights[0];
    CHECK(point.type == LightType::Point);
    checkNear(point.position, Vec3f(0, 3, 0));
    checkNear(point.intensity, Vec3f(1, 0.5f, 0.25f) * 10 * 0.5f);  // colour × intensity × light_scale

    const Light& spot = scene.lights[1];
    CHECK(spot.type == LightType::Spot);
    checkNear(spot.position, Vec3f(0, 4, 0));
    checkNear(spot.direction, Vec3f(0, -1, 0));  // −z under −90° about x
    checkNear(spot.intensity, Vec3f(20 * 0.5f));
    CHECK(spot.innerAngle == doctest::Approx(0.2 * 180 / kPi).epsilon(1e-6));
    CHECK(spot.outerAngle == doctest::Approx(0.4 * 180 / kPi).epsilon(1e-6));
    CHECK(scene.lightMotions[1].placement.has_value());
    // The frame state places them where the load did.
    checkNear(frameState(scene, 0.7).lights[1].direction, Vec3f(0, -1, 0));
    CHECK(warningsContaining(scene, "light range (1 light)") == 1);
  }

  TEST_CASE("metallic-roughness materials to Phong; textures by path with the sampler's wrap; v flipped") {
    ScratchDir cache;
    const CacheHome home(cache.root().string());
    const Scene scene = loadInclude(fixture("textured.gltf"));

    // Glass: base (0.5, 0.25, 1, 0.5), metallic 0, roughness 0.5, BLEND, base-colour texture.
    const Object& glassy = scene.objects[objectIndex(scene, "Glassy/0")];
    const Material& glass = scene.materials[size_t(glassy.material)];
    checkNear(glass.kd, Vec3f(0.5f, 0.25f, 1));
    checkNear(glass.ka, glass.kd);
    checkNear(glass.ks, Vec3f(0.04f));
    const double alpha = 0.5 * 0.5;
    CHECK(glass.shininess == doctest::Approx(2 / (alpha * alpha) - 2));  // 30
    CHECK(glass.opacity == doctest::Approx(0.5));
    REQUIRE(glass.kdTexture >= 0);
    const Texture& checker = scene.textures[size_t(glass.kdTexture)];
    CHECK(fs::equivalent(checker.path, fixture("checker.png")));
    CHECK(checker.colour);
    CHECK(checker.wrap == TextureWrap::Mirror);
    // Vertex (0, 0, 0) has glTF uv (0.25, 0.1): geri's v runs up, so (0.25, 0.9).
    bool found = false;
    for (size_t v = 0; v < glassy.mesh.positions.size(); ++v) {
      if (length(glassy.mesh.positions[v]) > kTolerance) continue;
      found = true;
      CHECK(glassy.mesh.uvs[v].x == doctest::Approx(0.25));
      CHECK(glassy.mesh.uvs[v].y == doctest::Approx(0.9));
    }
    CHECK(found);

    // Metal: metallic 1, roughness 1: no diffuse, the base colour as specular, the widest lobe.
    const Material& metal = scene.materials[size_t(scene.objects[objectIndex(scene, "Shiny/0")].material)];
    checkNear(metal.kd, Vec3f(0.0f));
    checkNear(metal.ks, Vec3f(0.9f, 0.6f, 0.3f));
    CHECK(metal.shininess == doctest::Approx(1));  // 2/1 − 2 = 0, clamped to 1
    checkNear(metal.reflectivity, Vec3f(0.0f));    // fully rough: no mirror
    checkNear(metal.emission, Vec3f(1.0f));
    REQUIRE(metal.emissionTexture >= 0);
    const Texture& embedded = scene.textures[size_t(metal.emissionTexture)];
    CHECK(embedded.wrap == TextureWrap::Clamp);
    CHECK(fs::path(embedded.path).parent_path() == cache.root() / "geri" / "gltf");
    CHECK(fs::path(embedded.path).extension() == ".png");
    CHECK(readText(embedded.path).substr(1, 3) == "PNG");

    // No material: the default grey, named after the file.
    const Material& plain = scene.materials[size_t(scene.objects[objectIndex(scene, "node#2/0")].material)];
    CHECK(plain.name == "textured/default");
    checkNear(plain.kd, Vec3f(0.8f));
    for (const Object& o : scene.objects) CHECK(o.mesh.triangleMaterials.size() == o.mesh.triangleCount());

    // Loading again reuses the cached image file.
    const Scene again = loadInclude(fixture("textured.gltf"));
    CHECK(again.textures[size_t(again.materials[size_t(again.objects[1].material)].emissionTexture)].path ==
          embedded.path);
  }

  TEST_CASE("a .glb with its image in a buffer view") {
    ScratchDir cache;
    const CacheHome home(cache.root().string());
    const Scene scene = loadInclude(fixture("binary.glb"));
    const Material& blue = scene.materials[size_t(scene.objects[objectIndex(scene, "Panel/0")].material)];
    REQUIRE(blue.kdTexture >= 0);
    const std::string path = scene.textures[size_t(blue.kdTexture)].path;
    CHECK(fs::path(path).parent_path() == cache.root() / "geri" / "gltf");
    CHECK(readText(path).substr(1, 3) == "PNG");
    checkNear(blue.kd, Vec3f(1.0f));  // the default base colour factor
  }

  TEST_CASE("a sparse accessor's substitutions are applied") {
    const Scene scene = loadInclude(fixture("sparse.gltf"));
    const Object& object = scene.objects[objectIndex(scene, "Sparse/0")];
    CHECK(meshHasPosition(object.mesh, Vec3f(0, 5, 0)));
    CHECK_FALSE(meshHasPosition(object.mesh, Vec3f(0, 1, 0)));
  }

  TEST_CASE("skins and morph targets load as a still mesh with one warning naming them") {
    const Scene scene = loadInclude(fixture("ignored.gltf"));
    objectIndex(scene, "Body/0");
    REQUIRE(warningsContaining(scene, "ignored:") == 1);
    CHECK(warningsContaining(scene, "ignored.gltf: ignored:") == 1);
    CHECK(warningsContaining(scene, "skins (1)") == 1);
    CHECK(warningsContaining(scene, "morph target weights (1 channel)") == 1);
    CHECK(warningsContaining(scene, "morph targets (1 primitive)") == 1);
    CHECK_FALSE(scene.animated());
  }

  TEST_CASE("malformed files fail with an InputError naming the file and the element") {
    ScratchDir dir;
    const std::string full = readText(fixture("hierarchy.gltf"));
    const std::string truncated = dir.write("truncated.gltf", full.substr(0, full.size() / 2));
    const std::string error = includeError(truncated);
    CHECK(error.find(truncated) == 0);
    CHECK(error.find("included from " + kSceneFile) != std::string::npos);

    const std::string badIndex = includeError(fixture("bad_index.gltf"));
    CHECK(badIndex.find(fixture("bad_index.gltf") + ": meshes[0].primitives[0]: index 9001 out of range, "
                                                    "accessor has 3 vertices") == 0);

    const std::string missing = includeError(fixture("missing_buffer.gltf"));
    CHECK(missing.find(fixture("missing_buffer.gltf") + ": bufferViews[0]: buffer 3 does not exist") == 0);

    // A buffer file that is not there.
    std::string external = readText(fixture("bad_index.gltf"));
    const size_t uri = external.find("data:application/octet-stream");
    external.replace(uri, external.find('"', uri) - uri, "nothere.bin");
    const std::string noFile = dir.write("external.gltf", external);
    const std::string noFileError = includeError(noFile);
    CHECK(noFileError.find(noFile) == 0);
    CHECK(noFileError.find("nothere.bin") != std::string::npos);

    // A required extension geri does not implement.
    std::string draco = full;
    draco.replace(draco.find("\"scene\""), 0, R"("extensionsRequired": ["KHR_draco_mesh_compression"], )");
    const std::string dracoError = includeError(dir.write("draco.gltf", draco));
    CHECK(dracoError.find("extensionsRequired: the file requires extension KHR_draco_mesh_compression") !=
          std::string::npos);
  }

  TEST_CASE("the demo scene loads with its camera, light and animation") {
    const Scene scene = loadScene(std::string(GERI_SOURCE_DIR) + "/scenes/gltf-demo.json");
    CHECK(scene.objects.size() == 3);
    CHECK(scene.lights.size() == 1);
    CHECK(scene.animated());
    CHECK(scene.cameraMotion.placement.has_value());
    CHECK(scene.warnings.empty());
    // Gold: metallic 1, roughness 0.3: a mirror weighted base · m · (1 − r)²; the dielectrics none.
    for (const Material& m : scene.materials) {
      if (m.name.find("Gold") != std::string::npos) checkNear(m.reflectivity, Vec3f(1.0f, 0.77f, 0.34f) * 0.49f);
      else checkNear(m.reflectivity, Vec3f(0.0f));
    }
  }
}

TEST_SUITE("gltf") {
  TEST_CASE("include keys: one camera source, files that must exist, the shapes an include takes") {
    auto error = [](const std::string& text) {
      try {
        loadSceneFromText(text, kSceneFile);
      } catch (const InputError& e) {
        return std::string(e.what());
      }
      return std::string("(no error)");
    };
    const std::string file = fixture("cameras_lights.gltf");
    CHECK(error(R"({"camera": {"position": [0, 0, 5]}, "include": {"file": ")" + file + R"(", "camera": 0}})")
              .find("include.camera: the scene has a \"camera\" block already; remove it to use a glTF camera") !=
          std::string::npos);
    CHECK(error(R"({"include": [{"file": ")" + file + R"(", "camera": 0}, {"file": ")" + file + R"(", "camera": 0}]})")
              .find("include[1].camera: another include already provides the camera") != std::string::npos);
    CHECK(error(R"({"include": "nowhere.gltf"})").find("glTF file \"" + std::string(GERI_TEST_DATA_DIR) +
                                                       "/gltf/nowhere.gltf\" does not exist or is not a file") !=
          std::string::npos);
    CHECK(error(R"({"include": 3})").find("include: expected a glTF file name or an object with \"file\"") !=
          std::string::npos);
    CHECK(error(R"({"include": {"file": ")" + file + R"(", "light_scal": 2}})").find("did you mean \"light_scale\"") !=
          std::string::npos);
    // A string, an object and an array of both are the same include.
    CHECK(loadSceneFromText(R"({"include": ")" + file + R"("})", kSceneFile).lights.size() ==
          loadSceneFromText(R"({"include": [{"file": ")" + file + R"("}]})", kSceneFile).lights.size());
  }
}
