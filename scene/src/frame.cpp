#include "geri/scene/frame.h"

#include <algorithm>
#include <cstdio>
#include <regex>

namespace geri {

bool Scene::animated() const {
  if (cameraMotion.animated()) return true;
  for (const Object& o : objects)
    if (o.moves()) return true;
  for (const LightMotion& l : lightMotions)
    if (l.animated()) return true;
  for (const MaterialMotion& m : materialMotions)
    if (m.animated()) return true;
  return false;
}

double frameTime(const RenderSettings& render, int frame) { return double(frame) / render.fps; }

Camera cameraAt(const Scene& scene, double t) {
  Camera c = scene.camera;
  const CameraMotion& m = scene.cameraMotion;
  if (m.placement) {
    const Transform world = m.placement->at(t);
    c.position = world.applyToPoint(Vec3f(0.0f));
    c.lookAt = c.position + normalize(world.applyToVector(Vec3f(0, 0, -1)));
    c.up = world.applyToVector(Vec3f(0, 1, 0));
  }
  if (m.position.animated()) c.position = m.position.at(t);
  if (m.lookAt.animated()) c.lookAt = m.lookAt.at(t);
  if (m.lookAlongPath && m.position.path) {
    const PathFrame f = m.position.path->path->frameAt(m.position.path->distanceAt(t));
    c.lookAt = c.position + Vec3f(float(f.tangent[0]), float(f.tangent[1]), float(f.tangent[2]));
  }
  if (m.up.animated()) c.up = m.up.at(t);
  if (m.fovY.animated()) c.fovY = std::clamp(m.fovY.at(t), 1e-3f, 179.9f);
  if (m.apertureRadius.animated()) c.apertureRadius = std::max(0.0f, m.apertureRadius.at(t));
  if (m.focusDistance.animated()) c.focusDistance = std::max(1e-6f, m.focusDistance.at(t));
  return c;
}

namespace {

Vec3f toVec3f(const std::array<double, 3>& v) { return Vec3f(float(v[0]), float(v[1]), float(v[2])); }

// Colours and intensities never go negative, whatever an overshooting curve does.
Vec3f nonNegative(const Vec3f& v) { return max(v, Vec3f(0.0f)); }

}  // namespace

FrameState frameState(const Scene& scene, double t) {
  FrameState state;
  state.time = t;
  state.camera = cameraAt(scene, t);
  state.lights = scene.lights;
  for (size_t i = 0; i < scene.lightMotions.size() && i < state.lights.size(); ++i) {
    const LightMotion& m = scene.lightMotions[i];
    Light& light = state.lights[i];
    if (m.placement) {
      const Transform world = m.placement->at(t);
      light.position = world.applyToPoint(Vec3f(0.0f));
      const Vec3f d = world.applyToVector(Vec3f(0, 0, -1));
      if (length(d) > 0) light.direction = normalize(d);
    }
    if (m.position) {
      light.position = toVec3f(m.position->evaluate(t));
      if (light.type == LightType::Quad) light.corner = light.position - 0.5f * (light.edge1 + light.edge2);
    }
    if (m.direction) {
      const Vec3f d = toVec3f(m.direction->evaluate(t));
      if (length(d) > 0) light.direction = normalize(d);
    }
    if (m.intensity) light.intensity = nonNegative(toVec3f(m.intensity->evaluate(t)));
  }
  state.materials = scene.materials;
  for (size_t i = 0; i < scene.materialMotions.size() && i < state.materials.size(); ++i) {
    const MaterialMotion& m = scene.materialMotions[i];
    Material& material = state.materials[i];
    if (m.kd) material.kd = nonNegative(toVec3f(m.kd->evaluate(t)));
    if (m.ka) material.ka = nonNegative(toVec3f(m.ka->evaluate(t)));
    else if (m.kd) material.ka = material.kd;
    if (m.ks) material.ks = nonNegative(toVec3f(m.ks->evaluate(t)));
    if (m.emission) material.emission = nonNegative(toVec3f(m.emission->evaluate(t)));
  }
  state.worldFromObject.reserve(scene.objects.size());
  for (const Object& o : scene.objects) state.worldFromObject.push_back(o.moves() ? o.placement.at(t) : o.worldFromObject);
  return state;
}

namespace {

// The pattern in the file-name part of `path`: [begin, end) and the digit count (0: unpadded).
bool findPattern(const std::string& path, size_t& begin, size_t& end, int& digits) {
  const size_t nameStart = path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1;
  const std::string name = path.substr(nameStart);
  std::smatch m;
  if (std::regex_search(name, m, std::regex("#+"))) {
    begin = nameStart + size_t(m.position(0));
    end = begin + size_t(m.length(0));
    digits = int(m.length(0));
    return true;
  }
  if (std::regex_search(name, m, std::regex("%(0([1-9]))?d"))) {
    begin = nameStart + size_t(m.position(0));
    end = begin + size_t(m.length(0));
    digits = m[2].length() ? std::stoi(m[2]) : 0;
    return true;
  }
  return false;
}

}  // namespace

bool hasFramePattern(const std::string& path) {
  size_t b, e;
  int d;
  return findPattern(path, b, e, d);
}

std::string framePath(const std::string& path, int frame) {
  size_t begin, end;
  int digits;
  if (!findPattern(path, begin, end, digits)) return path;
  char number[32];
  std::snprintf(number, sizeof number, "%0*d", digits, frame);
  return path.substr(0, begin) + number + path.substr(end);
}

}  // namespace geri
