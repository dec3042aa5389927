// A scene at one moment: the camera, lights, materials and object placements its animation gives
// at a time, and the frame-numbered file names of a sequence.
#pragma once

#include "geri/scene/scene.h"

#include <string>
#include <vector>

namespace geri {

struct FrameState {
  double time = 0;
  Camera camera;
  std::vector<Light> lights;
  std::vector<Material> materials;
  std::vector<Transform> worldFromObject;  // per object
};

// The time of frame k in seconds: k / fps.
double frameTime(const RenderSettings& render, int frame);

// Everything that moves, evaluated at `time` seconds.
FrameState frameState(const Scene& scene, double time);
Camera cameraAt(const Scene& scene, double time);

// Whether a file name has a frame-number pattern: a run of '#' (zero-padded to its length) or a
// printf-style %d or %0Nd (one only, in the file name, not the directories).
bool hasFramePattern(const std::string& path);
// The path with its pattern replaced by the frame number (as it is, if it has none).
std::string framePath(const std::string& path, int frame);

}  // namespace geri
