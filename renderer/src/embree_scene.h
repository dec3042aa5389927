// Private to the renderer: the Embree device and scene built from a geri Scene, and what the
// shader needs to know about each Embree geometry.
#pragma once

#include "geri/core/transform.h"
#include "geri/scene/scene.h"

#include <embree3/rtcore.h>

#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace geri::detail {

struct SphereData {
  Transform worldFromObject;
  Transform objectFromWorld;
  float radius;
  unsigned geomID;
};

struct GeometryRecord {
  int objectIndex = -1;
  const Object* object = nullptr;
  const SphereData* sphere = nullptr;  // set for spheres
  // Moving objects are instances: their placement at each of the frame's time steps (one
  // without motion blur), interpolated linearly between steps as Embree does.
  std::vector<Transform> steps;
  // With one step, its inverse, computed once per placement rather than once per hit.
  Transform objectFromWorldStill;
  bool instanced() const { return !steps.empty(); }
  Transform worldFromObjectAt(float time) const;
  // The inverse of worldFromObjectAt(time), `worldFromObject`.
  Transform objectFromWorldAt(const Transform& worldFromObject) const {
    return steps.size() == 1 ? objectFromWorldStill : worldFromObject.inverse();
  }
  // Sets steps (and the inverse of a single one).
  void setSteps(std::vector<Transform> placements) {
    steps = std::move(placements);
    if (steps.size() == 1) objectFromWorldStill = steps[0].inverse();
  }
};

// Whether the scene's trees take Embree's compact layout: render.bvh, or under "auto" whether
// its objects have kCompactBvhTriangles triangles or more.
bool compactLayout(const Scene& scene);

// Still scenes are one flat Embree scene. Animated ones keep every mesh's acceleration
// structure for the whole sequence: each moving object is its own scene under an instance, the
// still objects share one scene under an identity instance, and a frame only moves instances and
// rebuilds the small top level.
class EmbreeScene {
 public:
  // `timeSteps`: the transforms per moving object and frame (≥ 2 for motion blur).
  EmbreeScene(const Scene& scene, int threads, int timeSteps);
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  // Places the moving objects: per object (indexed as scene.objects), its transforms at the
  // time steps, ignored for still objects; then rebuilds the top level.
  void place(const std::vector<std::vector<Transform>>& steps);

  RTCScene handle() const { return top_.get(); }
  // The record of a hit: by its instance where it has one.
  const GeometryRecord& geometry(const RTCHit& hit) const {
    const unsigned inst = hit.instID[0];
    if (inst == RTC_INVALID_GEOMETRY_ID || inst == stillInstance_) return records_[hit.geomID];
    return records_[inst];
  }
  // The record of object i (indexed as scene.objects): a moving one's placements this frame.
  const GeometryRecord& record(size_t objectIndex) const { return records_[objectIndex]; }
  // A length scale of the scene (bounding-box diagonal), for epsilons that must be relative.
  float extent() const { return extent_; }
  // Whether the trees have Embree's compact layout (render.bvh, or "auto" on a large scene).
  bool compact() const { return compact_; }

 private:
  void throwIfFailed(const char* during);

  struct DeviceRelease {
    void operator()(RTCDevice d) const { rtcReleaseDevice(d); }
  };
  struct SceneRelease {
    void operator()(RTCScene s) const { rtcReleaseScene(s); }
  };
  // Owned through unique_ptr so a constructor that throws half-way still releases them.
  std::unique_ptr<RTCDeviceTy, DeviceRelease> device_;
  std::unique_ptr<RTCSceneTy, SceneRelease> top_;
  std::vector<std::unique_ptr<RTCSceneTy, SceneRelease>> children_;  // moving objects', still objects'
  std::vector<RTCGeometry> instances_;  // per object: its instance (owned by top_), or null
  unsigned stillInstance_ = RTC_INVALID_GEOMETRY_ID;
  int timeSteps_ = 1;
  bool compact_ = false;
  std::vector<GeometryRecord> records_;
  std::vector<SphereData> spheres_;
  float extent_ = 1.0f;
  std::string error_;
};

}  // namespace geri::detail
