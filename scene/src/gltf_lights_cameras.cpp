#include "gltf_lights_cameras.h"

#include "geri/core/error.h"
#include "json_reader.h"  // didYouMean, joinQuoted

// Debian ships tinygltf as a shared library with the implementation compiled in.
#include <tiny_gltf.h>

#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace geri::detail {

namespace {

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;

std::string cameraLabel(const GltfFile& file, size_t c) {
  return file.model.cameras[c].name.empty() ? gltfIndexed("cameras", c) : file.model.cameras[c].name;
}

[[noreturn]] void failCamera(const GltfFile& file, const std::string& problem) {
  throw InputError({file.include.sceneFile, 0, 0, file.include.where + ".camera"}, problem);
}

size_t chosenCamera(const GltfFile& file) {
  const size_t count = file.model.cameras.size();
  if (file.include.cameraIndex) {
    if (size_t(*file.include.cameraIndex) >= count)
      failCamera(file, "camera index " + std::to_string(*file.include.cameraIndex) + " is out of range; " + file.include.path +
                 " has " + std::to_string(count) + " camera" + (count == 1 ? "" : "s"));
    return size_t(*file.include.cameraIndex);
  }
  std::vector<std::string> names;
  for (size_t c = 0; c < count; ++c) {
    if (file.model.cameras[c].name == *file.include.cameraName) return c;
    names.push_back(cameraLabel(file, c));
  }
  failCamera(file, "no camera named \"" + *file.include.cameraName + "\" in " + file.include.path +
             didYouMean(*file.include.cameraName, names) +
             (names.empty() ? "; the file has no cameras" : "; its cameras are " + joinQuoted(names)));
}

}  // namespace

void addGltfLight(GltfFile& file, const GltfNodeTree& nodes, size_t n) {
  const tinygltf::Node& node = file.model.nodes[n];
  const auto it = node.extensions.find("KHR_lights_punctual");
  if (it == node.extensions.end()) return;
  const std::string name = gltfIndexed("nodes", n) + ".extensions.KHR_lights_punctual";
  if (!it->second.Has("light") || !it->second.Get("light").IsNumber()) file.fail(name, "has no light index");
  const int index = it->second.Get("light").GetNumberAsInt();
  file.checkIndex(index, file.model.lights.size(), name, "light");
  const tinygltf::Light& source = file.model.lights[size_t(index)];
  const std::string lightName = "extensions.KHR_lights_punctual.lights[" + std::to_string(index) + "]";

  Light light;
  if (source.type == "point") light.type = LightType::Point;
  else if (source.type == "spot") light.type = LightType::Spot;
  else if (source.type == "directional") light.type = LightType::Directional;
  else file.fail(lightName, "type \"" + source.type + "\" is not one of \"point\", \"spot\", \"directional\"");
  Vec3f colour(1.0f);
  if (!source.color.empty()) {
    file.requireNumbers(source.color, 3, lightName, "color");
    colour = gltfVec3(source.color);
  }
  if (!std::isfinite(source.intensity) || source.intensity < 0)
    file.fail(lightName, "intensity is not a non-negative number");
  light.intensity = colour * float(source.intensity) * file.include.lightScale;
  if (light.type == LightType::Spot) {
    const double inner = source.spot.innerConeAngle, outer = source.spot.outerConeAngle;
    if (!(inner >= 0 && inner < outer && outer <= 3.14159265358979323846 / 2))
      file.fail(lightName, "spot cone angles (inner " + std::to_string(inner) + ", outer " + std::to_string(outer) +
                          ") must satisfy 0 <= inner < outer <= pi/2");
    light.innerAngle = float(inner * kDegreesPerRadian);
    light.outerAngle = float(outer * kDegreesPerRadian);
  }
  if (source.range > 0) file.ignored.add("light range", "light");

  LightMotion motion;
  motion.placement = nodes.placementOf(n);
  const Transform world = motion.placement->at(0);
  light.position = world.applyToPoint(Vec3f(0.0f));
  const Vec3f direction = world.applyToVector(Vec3f(0, 0, -1));
  if (length(direction) > 0) light.direction = normalize(direction);
  file.scene.lights.push_back(light);
  file.scene.lightMotions.resize(file.scene.lights.size());
  file.scene.lightMotions.back() = std::move(motion);
}

void selectGltfCamera(GltfFile& file, const GltfNodeTree& nodes, const std::map<int, int>& cameraNodes) {
  const size_t c = chosenCamera(file);
  const tinygltf::Camera& camera = file.model.cameras[c];
  const std::string label = "camera \"" + cameraLabel(file, c) + "\" (cameras[" + std::to_string(c) + "])";
  if (camera.type != "perspective")
    failCamera(file, label + " of " + file.include.path + " is " + camera.type + "; geri renders perspective cameras only");
  const double yfov = camera.perspective.yfov;
  if (!(yfov > 0 && yfov < 3.14159265358979323846))
    file.fail(gltfIndexed("cameras", c), "perspective.yfov " + std::to_string(yfov) + " is not in (0, pi) radians");
  const auto node = cameraNodes.find(int(c));
  if (node == cameraNodes.end())
    failCamera(file, label + " of " + file.include.path + " is used by no node of the scene, so it has no place");
  const Placement placement = nodes.placementOf(size_t(node->second));
  const Transform world = placement.at(0);
  Camera& out = file.scene.camera;
  out.position = world.applyToPoint(Vec3f(0.0f));
  out.lookAt = out.position + normalize(world.applyToVector(Vec3f(0, 0, -1)));
  out.up = world.applyToVector(Vec3f(0, 1, 0));
  out.fovY = float(yfov * kDegreesPerRadian);
  file.scene.cameraMotion.placement = placement;
}

}  // namespace geri::detail
