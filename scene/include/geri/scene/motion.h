// What moves in a scene, as functions of time in seconds: the curves the scene format's
// "animation" blocks and glTF animations are read into, and the transform chains objects,
// glTF cameras and lights hang from. Evaluated per frame (and per sample under motion blur) by
// frameState() in frame.h.
#pragma once

#include "geri/animation/path.h"
#include "geri/animation/rotation.h"
#include "geri/animation/track.h"
#include "geri/core/transform.h"
#include "geri/core/vec.h"

#include <memory>
#include <optional>
#include <vector>

namespace geri {

// A path followed at constant speed: the whole length over [t0, t1].
struct PathMotion {
  std::shared_ptr<const CubicPath> path;
  double t0 = 0, t1 = 1;
  Extrapolation extrapolation = Extrapolation::Hold;
  double distanceAt(double t) const;
};

// A 3-vector over time: a constant, a keyframe track (spacetime-planned motions are sampled into
// a Catmull-Rom track of their solution) or a path.
struct Vec3Curve {
  Vec3f constant{0.0f};
  std::optional<Track<3>> track;
  std::optional<PathMotion> path;
  bool animated() const { return track || path; }
  Vec3f at(double t) const;
};

inline Vec3Curve unitScale() {
  Vec3Curve c;
  c.constant = Vec3f(1.0f);
  return c;
}

struct ScalarCurve {
  float constant = 0;
  std::optional<Track<1>> track;
  bool animated() const { return track.has_value(); }
  float at(double t) const;
};

enum class RotationInterpolation {
  Step,
  Slerp,        // per segment along the shorter arc
  Squad,        // smooth through the keys (Shoemake)
  CubicSpline,  // glTF CUBICSPLINE: Hermite on the components with the file's tangents, normalised
};

// A rotation over time: a constant, keyframes, or taken from the layer's translation path
// (its frame) or from a target to face.
struct RotationCurve {
  enum class Kind { Constant, Keys, FollowPath, LookAt };
  Kind kind = Kind::Constant;
  Quaternion constant;
  RotationInterpolation interpolation = RotationInterpolation::Slerp;
  Extrapolation extrapolation = Extrapolation::Hold;
  std::vector<double> times;
  std::vector<Quaternion> keys;
  std::optional<Track<4>> cubic;  // CubicSpline: the components with their tangents
  Vec3f target{0.0f};             // LookAt
  bool animated() const { return kind != Kind::Constant; }
};

// One level of a transform chain: translate · rotate · scale, each a curve, or a fixed matrix.
// An oriented rotation (FollowPath, LookAt) turns the object's +x axis along the direction of
// travel (the path's tangent) or towards the target, and +y along the path's normal or as close
// to world +y as it can, then applies the constant `base` rotation inside that.
struct TransformLayer {
  std::optional<Transform> matrix;
  Vec3Curve translate;
  RotationCurve rotate;
  Vec3Curve scale = unitScale();
  Quaternion base;  // FollowPath, LookAt: the rotation applied before the orienting one
  bool animated() const { return !matrix && (translate.animated() || rotate.animated() || scale.animated()); }
  Transform at(double t) const;
};

// A chain of layers, outermost first: world = layers[0] · layers[1] · … (a glTF node under its
// parents, under the include's own transform).
struct Placement {
  std::vector<TransformLayer> layers;
  bool animated() const;
  Transform at(double t) const;
};

// The camera over time: each key as a curve (constants from the camera block), or — for a glTF
// camera — hung from a placement, looking down its −z with +y up. `lookAlongPath`: look_at is
// the position plus the position path's tangent.
struct CameraMotion {
  Vec3Curve position, lookAt, up;
  ScalarCurve fovY, apertureRadius, focusDistance;
  bool lookAlongPath = false;
  std::optional<Placement> placement;
  bool animated() const;
};

// A light over time. `placement` (glTF lights) moves the position (from the origin) and the
// direction (from −z).
struct LightMotion {
  std::optional<Track<3>> position, direction, intensity;
  std::optional<Placement> placement;
  bool animated() const { return position || direction || intensity || (placement && placement->animated()); }
};

struct MaterialMotion {
  std::optional<Track<3>> ka, kd, ks, emission;
  bool animated() const { return ka || kd || ks || emission; }
};

}  // namespace geri
