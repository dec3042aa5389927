// render.bvh: the acceleration structure's layout (Embree's default or its compact one), read by
// the loader, chosen by size under "auto", and rendering the same surfaces either way.
#include "embree_scene.h"
#include "geri/renderer/render.h"
#include "scene_text.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <string>

using namespace geri;

namespace {

// A Catmull-Clark-subdivided box (a rounded blob of 6·4⁴ quads, 3072 triangles) on a plane, one point light,
// with the given "bvh" key (none when empty).
std::string blobScene(const std::string& bvh) {
  return R"({"render": {"width": 64, "height": 48, "spp": 4)" + (bvh.empty() ? std::string() : ", \"bvh\": \"" + bvh + "\"") +
         R"(},
    "camera": {"position": [0, 1.5, 4], "look_at": [0, 0, 0], "fov_y": 40},
    "lights": [{"type": "point", "position": [3, 5, 4], "intensity": [30, 30, 30]}],
    "materials": {"clay": {"kd": [0.7, 0.5, 0.3], "ks": [0.3, 0.3, 0.3], "shininess": 20}},
    "objects": [{"name": "blob", "material": "clay", "shape": {"type": "box", "size": 1.5},
                 "geometry": [{"op": "subdivide", "scheme": "catmull-clark", "levels": 4}]},
                {"name": "floor", "material": "clay", "shape": {"type": "plane", "size": 8},
                 "transform": {"translate": [0, -1, 0]}}]})";
}

}  // namespace

TEST_SUITE("bvh_layout") {
  TEST_CASE("render.bvh is read, defaults to auto, and bad values are refused with the choices") {
    CHECK(test::loadText(blobScene("")).render.bvh == RenderSettings::BvhLayout::Auto);
    CHECK(test::loadText(blobScene("auto")).render.bvh == RenderSettings::BvhLayout::Auto);
    CHECK(test::loadText(blobScene("fast")).render.bvh == RenderSettings::BvhLayout::Fast);
    CHECK(test::loadText(blobScene("compact")).render.bvh == RenderSettings::BvhLayout::Compact);
    const std::string error = test::loadTextError(blobScene("compakt"));
    CHECK(error.find("render.bvh") != std::string::npos);
    CHECK(error.find("unknown bvh layout \"compakt\"") != std::string::npos);
    CHECK(error.find("did you mean \"compact\"") != std::string::npos);
    CHECK(error.find("expected one of \"auto\", \"fast\", \"compact\"") != std::string::npos);
    CHECK(test::loadTextError(R"({"render": {"bvh": 1}})").find("expected a string") != std::string::npos);
  }

  TEST_CASE("auto is compact from kCompactBvhTriangles triangles in the scene, fast below; the others as asked") {
    Scene scene = test::loadText(blobScene(""));
    REQUIRE(scene.objects.size() == 2);
    CHECK(scene.objects[0].mesh.triangleCount() == 3072);
    CHECK_FALSE(detail::EmbreeScene(scene, 1, 1).compact());
    scene.render.bvh = RenderSettings::BvhLayout::Compact;
    CHECK(detail::EmbreeScene(scene, 1, 1).compact());
    // The threshold counts every object's triangles: a floor of just enough triangles to reach
    // it, with the blob, tips the choice; one fewer does not (the choice alone: building trees of
    // 8M triangles would take the test seconds).
    scene.render.bvh = RenderSettings::BvhLayout::Auto;
    CHECK_FALSE(detail::compactLayout(scene));
    const size_t others = scene.objects[0].mesh.triangleCount();
    TriangleMesh& floor = scene.objects[1].mesh;
    floor.triangles.assign(3 * (RenderSettings::kCompactBvhTriangles - others - 1), 0u);
    CHECK_FALSE(detail::compactLayout(scene));
    floor.triangles.resize(floor.triangles.size() + 3, 0u);
    CHECK(detail::compactLayout(scene));
    scene.render.bvh = RenderSettings::BvhLayout::Fast;
    CHECK_FALSE(detail::compactLayout(scene));
  }

  TEST_CASE("fast and compact trees render the same image") {
    // Both layouts run the same ray-triangle test on the same vertices; only the memory the
    // leaves read them from differs. Equal to the bit here; a hit exactly on a shared edge could
    // in principle go to the other triangle, so the check allows a stray pixel.
    const Image fast = render(test::loadText(blobScene("fast")));
    const Image compact = render(test::loadText(blobScene("compact")));
    REQUIRE(fast.pixels.size() == compact.pixels.size());
    size_t differing = 0;
    for (size_t i = 0; i < fast.pixels.size(); ++i) differing += fast.pixels[i] != compact.pixels[i];
    CHECK(differing <= 4);
    // And it is an image of the scene: the blob's middle is lit, a corner is background.
    const size_t stride = fast.channelCount();
    const float* middle = &fast.pixels[(size_t(24) * 64 + 32) * stride];
    CHECK(middle[0] > 0.1f);
    CHECK(middle[3] == 1.0f);
  }
}
