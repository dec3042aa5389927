#include "sections/lights_section.h"

#include "sections/animation_section.h"

#include <algorithm>
#include <string>

namespace geri::detail {

void readLightsSection(const Node& node, Scene& scene, ObjectLights& objectLights) {
  node.expectArray();
  for (size_t i = 0; i < node.size(); ++i) {
    const Node l = node.element(i);
    l.expectObject();
    if (!l.value().contains("type")) l.fail("missing required key \"type\"");
    const Node typeNode = l.member("type");
    const std::string type = typeNode.string();
    Light light;
    if (type == "point") {
      ObjectReader o(l, {"type", "animation", "position", "intensity"});
      o.finish();
      light.type = LightType::Point;
      light.position = o.get("position").vec3();
      light.intensity = o.get("intensity").colour();
    } else if (type == "directional") {
      ObjectReader o(l, {"type", "animation", "direction", "intensity"});
      o.finish();
      light.type = LightType::Directional;
      light.direction = o.get("direction").direction();
      light.intensity = o.get("intensity").colour();
    } else if (type == "spot") {
      ObjectReader o(l, {"type", "animation", "position", "direction", "inner_angle", "outer_angle", "intensity"});
      o.finish();
      light.type = LightType::Spot;
      light.position = o.get("position").vec3();
      light.direction = o.get("direction").direction();
      light.intensity = o.get("intensity").colour();
      if (auto v = o.optional("outer_angle")) light.outerAngle = float(v->number(0, 90));
      if (auto v = o.optional("inner_angle")) light.innerAngle = float(v->number(0, 90));
      if (!(light.innerAngle <= light.outerAngle) || !(light.outerAngle > 0))
        l.fail("spot light needs 0 <= inner_angle <= outer_angle, outer_angle > 0 (degrees)");
    } else if (type == "quad") {
      ObjectReader o(l, {"type", "animation", "corner", "edge1", "edge2", "intensity"});
      o.finish();
      light.type = LightType::Quad;
      light.corner = o.get("corner").vec3();
      light.edge1 = o.get("edge1").vec3();
      light.edge2 = o.get("edge2").vec3();
      light.intensity = o.get("intensity").colour();
      const Vec3f n = cross(light.edge1, light.edge2);
      if (!(length(n) > 1e-12f * length(light.edge1) * length(light.edge2)) || !(length(n) > 0))
        l.fail("quad light edges are zero or parallel; expected two edges spanning a parallelogram");
    } else if (type == "sphere") {
      ObjectReader o(l, {"type", "animation", "position", "radius", "intensity"});
      o.finish();
      light.type = LightType::Sphere;
      light.position = o.get("position").vec3();
      light.radius = float(o.get("radius").number());
      if (!(light.radius > 0)) l.member("radius").fail("expected a radius > 0");
      light.intensity = o.get("intensity").colour();
    } else if (type == "object") {
      // Resolved once the objects are read (checkObjectLights).
      ObjectReader o(l, {"type", "object"});
      o.finish();
      light.type = LightType::Object;
      objectLights.emplace_back(scene.lights.size(), o.get("object"));
    } else {
      const std::vector<std::string> choices{"point", "directional", "spot", "quad", "sphere", "object"};
      typeNode.fail("unknown light type \"" + type + "\"" + didYouMean(type, choices) + "; expected one of " +
                    joinQuoted(choices));
    }
    if (l.value().contains("animation")) {
      scene.lightMotions.resize(scene.lights.size() + 1);
      scene.lightMotions.back() = readLightAnimation(l.member("animation"), light);
    }
    scene.lights.push_back(light);
  }
}

void checkObjectLights(Scene& scene, const ObjectLights& objectLights) {
  for (const auto& [lightIndex, node] : objectLights) {
    const std::string name = node.nonEmptyString();
    auto it = std::find_if(scene.objects.begin(), scene.objects.end(), [&](const Object& o) { return o.name == name; });
    if (it == scene.objects.end()) {
      std::vector<std::string> names;
      for (const Object& o : scene.objects) names.push_back(o.name);
      node.fail("no object is named \"" + name + "\"" + didYouMean(name, names));
    }
    if (it->kind == ShapeKind::Curve) node.fail("object \"" + name + "\" is a curve; only meshes and spheres can be lights");
    bool emits = false;
    auto emitting = [&](int m) { const Vec3f& e = scene.materials[size_t(m)].emission; return e.x > 0 || e.y > 0 || e.z > 0; };
    if (it->kind == ShapeKind::Sphere) emits = emitting(it->material);
    for (int32_t m : it->mesh.triangleMaterials) emits = emits || emitting(m);
    if (!emits) node.fail("object \"" + name + "\" emits nothing; give its material an \"emission\" to make it a light");
    scene.lights[lightIndex].object = int(it - scene.objects.begin());
  }
}

}  // namespace geri::detail
