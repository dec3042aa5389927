#include "geri/scene/motion.h"

#include <algorithm>
#include <cmath>

namespace geri {

namespace {

Vec3f toVec3f(const std::array<double, 3>& v) { return Vec3f(float(v[0]), float(v[1]), float(v[2])); }

// Time t brought into [first, last] by repetition (cycle) or left as it is (hold: callers clamp).
double wrapTime(double t, double first, double last, Extrapolation e) {
  if (e != Extrapolation::Cycle || !(last > first)) return t;
  const double span = last - first;
  return first + (t - first) - span * std::floor((t - first) / span);
}

// The rotation whose columns are the orthonormal right-handed frame (x, y, z).
Transform frameRotation(const Vec3f& x, const Vec3f& y, const Vec3f& z) {
  return Transform({x.x, y.x, z.x, 0, x.y, y.y, z.y, 0, x.z, y.z, z.z, 0, 0, 0, 0, 1});
}

Transform quaternionTransform(const Quaternion& q) { return Transform::rotateQuaternion(q.w, q.x, q.y, q.z); }

Quaternion rotationAt(const RotationCurve& r, double t) {
  const size_t n = r.keys.size();
  if (r.kind != RotationCurve::Kind::Keys || n == 0) return r.constant;
  if (n == 1) return r.keys[0];
  t = wrapTime(t, r.times.front(), r.times.back(), r.extrapolation);
  if (r.interpolation == RotationInterpolation::Squad) return squad(r.times, r.keys, t);
  if (r.interpolation == RotationInterpolation::CubicSpline && r.cubic) {
    const std::array<double, 4> c = r.cubic->evaluate(t);
    return Quaternion{c[0], c[1], c[2], c[3]}.normalized();
  }
  if (t <= r.times.front()) return r.keys.front();
  if (t >= r.times.back()) return r.keys.back();
  size_t i = size_t(std::upper_bound(r.times.begin(), r.times.end(), t) - r.times.begin());
  i = std::min(n - 2, i == 0 ? 0 : i - 1);
  if (r.interpolation == RotationInterpolation::Step) return r.keys[i];
  const double s = (t - r.times[i]) / (r.times[i + 1] - r.times[i]);
  return slerp(r.keys[i], r.keys[i + 1], s);
}

}  // namespace

double PathMotion::distanceAt(double t) const {
  t = wrapTime(t, t0, t1, extrapolation);
  const double s = std::clamp((t - t0) / (t1 - t0), 0.0, 1.0);
  return s * path->length();
}

Vec3f Vec3Curve::at(double t) const {
  if (path) return toVec3f(path->path->positionAt(path->distanceAt(t)));
  if (track) return toVec3f(track->evaluate(t));
  return constant;
}

float ScalarCurve::at(double t) const { return track ? float(track->evaluate(t)[0]) : constant; }

Transform TransformLayer::at(double t) const {
  if (matrix) return *matrix;
  const Vec3f position = translate.at(t);
  Transform rotation;
  switch (rotate.kind) {
    case RotationCurve::Kind::Constant:
    case RotationCurve::Kind::Keys:
      rotation = quaternionTransform(rotationAt(rotate, t));
      break;
    case RotationCurve::Kind::FollowPath: {
      if (translate.path) {
        const PathFrame f = translate.path->path->frameAt(translate.path->distanceAt(t));
        rotation = frameRotation(toVec3f(f.tangent), toVec3f(f.normal), toVec3f(f.binormal)) * quaternionTransform(base);
      }
      break;
    }
    case RotationCurve::Kind::LookAt: {
      const Vec3f towards = rotate.target - position;
      if (length(towards) > 0) {
        const Vec3f x = normalize(towards);
        Vec3f up(0, 1, 0);
        if (length(cross(x, up)) < 1e-6f) up = Vec3f(0, 0, 1);
        const Vec3f y = normalize(up - x * dot(x, up));
        rotation = frameRotation(x, y, cross(x, y)) * quaternionTransform(base);
      } else {
        rotation = quaternionTransform(base);
      }
      break;
    }
  }
  return Transform::translate(position) * rotation * Transform::scale(scale.at(t));
}

bool Placement::animated() const {
  return std::any_of(layers.begin(), layers.end(), [](const TransformLayer& l) { return l.animated(); });
}

Transform Placement::at(double t) const {
  Transform world;
  for (const TransformLayer& layer : layers) world = world * layer.at(t);
  return world;
}

bool CameraMotion::animated() const {
  return position.animated() || lookAt.animated() || up.animated() || fovY.animated() || apertureRadius.animated() ||
         focusDistance.animated() || (placement && placement->animated());
}

}  // namespace geri
