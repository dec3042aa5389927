// The perspective camera, pinhole or thin lens: film positions in pixels (and lens samples) to
// world-space rays.
#pragma once

#include "geri/core/vec.h"
#include "geri/scene/scene.h"

#include <array>

namespace geri {

class PerspectiveCamera {
 public:
  PerspectiveCamera(const Camera& camera, int width, int height);

  // The unit-direction ray through film position (filmX, filmY), in pixels with (0, 0) the
  // top-left corner of the image and (width, height) the bottom-right; pixel (i, j) covers
  // [i, i+1) x [j, j+1).
  void generateRay(float filmX, float filmY, Vec3f& origin, Vec3f& direction) const {
    const float sx = (2.0f * filmX * invWidth_ - 1.0f) * halfWidth_;
    const float sy = (1.0f - 2.0f * filmY * invHeight_) * halfHeight_;
    origin = position_;
    direction = normalize(forward_ + sx * right_ + sy * up_);
  }

  // The same through the thin lens: (lensU, lensV) in [0, 1)² picks the point on the aperture
  // disc (by Shirley & Chiu's concentric map, which keeps a stratified pattern stratified), and the
  // ray passes through where the pinhole ray meets the plane of focus, so that plane stays sharp
  // and a point at depth z spreads over a circle of confusion of radius
  // aperture·|z − focus|/z on that plane. Without an aperture, the pinhole ray.
  void generateRay(float filmX, float filmY, float lensU, float lensV, Vec3f& origin, Vec3f& direction) const;

  bool thinLens() const { return apertureRadius_ > 0; }

  // Distance of world point p from the camera along the viewing axis (camera-space depth).
  float depth(const Vec3f& p) const { return dot(p - position_, forward_); }

  // The film position of world point p; false when p is not in front of the camera.
  bool project(const Vec3f& p, float& filmX, float& filmY) const;

  // The camera's matrices, row-major, for column vectors (p′ = M·p), as the EXR header's
  // worldToCamera and worldToNDC give them (docs/scene-format.md, Output): camera space has x to
  // the image's right, y up and z along the view (left-handed, as pbrt-v4's); NDC is the image
  // from (0, 0) at its top-left corner to (1, 1) at its bottom-right, after dividing by w (the
  // depth), with z/w = 1/depth. A thin lens projects as its pinhole at the lens centre.
  std::array<double, 16> worldToCamera() const;
  std::array<double, 16> worldToNdc() const;

  const Vec3f& position() const { return position_; }
  const Vec3f& forward() const { return forward_; }

 private:
  Vec3f position_, forward_, right_, up_;
  float halfWidth_, halfHeight_;  // tan of the half angles
  float apertureRadius_ = 0, focusDistance_ = 1;
  float invWidth_, invHeight_;
};

}  // namespace geri
