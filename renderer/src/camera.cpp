#include "geri/renderer/camera.h"

#include <cmath>

namespace geri {

PerspectiveCamera::PerspectiveCamera(const Camera& camera, int width, int height)
    : position_(camera.position),
      invWidth_(1.0f / float(width)),
      invHeight_(1.0f / float(height)) {
  forward_ = normalize(camera.lookAt - camera.position);
  right_ = normalize(cross(forward_, camera.up));
  up_ = cross(right_, forward_);
  halfHeight_ = float(std::tan(double(camera.fovY) * M_PI / 360.0));
  halfWidth_ = halfHeight_ * float(width) / float(height);
  apertureRadius_ = camera.apertureRadius;
  focusDistance_ = camera.focusDistance > 0 ? camera.focusDistance : dot(camera.lookAt - camera.position, forward_);
}

void PerspectiveCamera::generateRay(float filmX, float filmY, float lensU, float lensV, Vec3f& origin,
                                    Vec3f& direction) const {
  generateRay(filmX, filmY, origin, direction);
  if (!(apertureRadius_ > 0)) return;
  // Shirley & Chiu 1997, "A low distortion map between disk and square".
  const float a = 2.0f * lensU - 1.0f, b = 2.0f * lensV - 1.0f;
  float r = 0, phi = 0;
  if (a != 0 || b != 0) {
    if (std::fabs(a) > std::fabs(b)) {
      r = a;
      phi = float(M_PI / 4) * (b / a);
    } else {
      r = b;
      phi = float(M_PI / 2) - float(M_PI / 4) * (a / b);
    }
  }
  const Vec3f focus = origin + direction * (focusDistance_ / dot(direction, forward_));
  origin = position_ + (apertureRadius_ * r) * (std::cos(phi) * right_ + std::sin(phi) * up_);
  direction = normalize(focus - origin);
}

std::array<double, 16> PerspectiveCamera::worldToCamera() const {
  auto row = [&](const Vec3f& axis) {
    return std::array<double, 4>{axis.x, axis.y, axis.z, -(double(axis.x) * position_.x + double(axis.y) * position_.y +
                                                            double(axis.z) * position_.z)};
  };
  const auto x = row(right_), y = row(up_), z = row(forward_);
  return {x[0], x[1], x[2], x[3], y[0], y[1], y[2], y[3], z[0], z[1], z[2], z[3], 0, 0, 0, 1};
}

std::array<double, 16> PerspectiveCamera::worldToNdc() const {
  // ndc.x = (1 + x/(z·tan½fov_x))/2, ndc.y = (1 − y/(z·tan½fov_y))/2, as project() places pixels.
  const double hw = halfWidth_, hh = halfHeight_;
  const std::array<double, 16> ndcFromCamera{0.5 / hw, 0, 0.5, 0, 0, -0.5 / hh, 0.5, 0, 0, 0, 0, 1, 0, 0, 1, 0};
  const std::array<double, 16> c = worldToCamera();
  std::array<double, 16> m{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) m[size_t(4 * i + j)] += ndcFromCamera[size_t(4 * i + k)] * c[size_t(4 * k + j)];
  return m;
}

bool PerspectiveCamera::project(const Vec3f& p, float& filmX, float& filmY) const {
  const Vec3f d = p - position_;
  const float z = dot(d, forward_);
  if (!(z > 0)) return false;
  const float sx = dot(d, right_) / (z * halfWidth_);
  const float sy = dot(d, up_) / (z * halfHeight_);
  filmX = 0.5f * (sx + 1.0f) / invWidth_;
  filmY = 0.5f * (1.0f - sy) / invHeight_;
  return true;
}

}  // namespace geri
