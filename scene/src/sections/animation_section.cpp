#include "sections/animation_section.h"

#include "geri/animation/spacetime.h"

#include <cmath>
#include <memory>

namespace geri::detail {

namespace {

constexpr size_t kMaxKeys = 1 << 20;

Extrapolation readExtrapolation(const ObjectReader& o) {
  if (auto e = o.optional("extrapolation"))
    return e->choice({"hold", "cycle"}, "extrapolation") == "cycle" ? Extrapolation::Cycle : Extrapolation::Hold;
  return Extrapolation::Hold;
}

template <int N>
std::array<double, N> readValue(const Node& node) {
  std::array<double, N> v{};
  if constexpr (N == 1) {
    v[0] = node.number();
  } else {
    const Vec3f x = node.vec3();
    for (int i = 0; i < N; ++i) v[size_t(i)] = x[i];
  }
  return v;
}

// The keys array: [[t, value], …] with, per interpolation, a third element
// {"in": …, "out": …} — tangents (value per second) for hermite, handles [dt, dvalue] for bezier.
template <int N>
Track<N> readTrack(const Node& node, const char* what) {
  ObjectReader o(node, {"interpolation", "extrapolation", "keys"});
  o.finish();
  Track<N> track;
  const std::vector<std::string> names{"step", "linear", "catmull-rom", "hermite", "bezier", "bspline"};
  const Interpolation kinds[] = {Interpolation::Step,    Interpolation::Linear, Interpolation::CatmullRom,
                                 Interpolation::Hermite, Interpolation::Bezier, Interpolation::BSpline};
  if (auto i = o.optional("interpolation")) {
    const std::string name = i->choice(names, "interpolation");
    track.interpolation = kinds[std::find(names.begin(), names.end(), name) - names.begin()];
  }
  track.extrapolation = readExtrapolation(o);
  const Node keys = o.get("keys");
  keys.expectArray();
  if (keys.size() == 0) keys.fail(std::string("a ") + what + " track needs at least one key");
  if (keys.size() > kMaxKeys) keys.fail("too many keys; expected at most " + std::to_string(kMaxKeys));
  for (size_t k = 0; k < keys.size(); ++k) {
    const Node key = keys.element(k);
    key.expectArray();
    const bool tangents = track.interpolation == Interpolation::Hermite || track.interpolation == Interpolation::Bezier;
    if (key.size() != 2 && !(tangents && key.size() == 3))
      key.fail(tangents ? "expected [time, value] or [time, value, {\"in\": …, \"out\": …}]" : "expected [time, value]");
    Keyframe<N> f;
    f.time = key.element(0).number();
    f.value = readValue<N>(key.element(1));
    if (!track.keys.empty() && !(f.time > track.keys.back().time))
      key.element(0).fail("key times must increase strictly; this one follows " + std::to_string(track.keys.back().time));
    if (key.size() == 3) {
      ObjectReader t(key.element(2), {"in", "out"});
      t.finish();
      if (track.interpolation == Interpolation::Hermite) {
        f.inTangent = readValue<N>(t.get("in"));
        f.outTangent = readValue<N>(t.get("out"));
      } else {
        auto handle = [&](const char* side, double& dt, std::array<double, N>& dv, bool incoming) {
          const Node h = t.get(side);
          h.expectArray();
          if (h.size() != 2) h.fail("expected a handle [time offset, value offset]");
          dt = h.element(0).number();
          if (incoming ? dt > 0 : dt < 0)
            h.element(0).fail(incoming ? "an incoming handle's time offset must be ≤ 0" : "an outgoing handle's time offset must be ≥ 0");
          dv = readValue<N>(h.element(1));
        };
        handle("in", f.inTime, f.inTangent, true);
        handle("out", f.outTime, f.outTangent, false);
      }
    } else if (track.interpolation == Interpolation::Hermite && keys.size() > 1) {
      key.fail("hermite keys need their tangents: [time, value, {\"in\": …, \"out\": …}]");
    } else if (track.interpolation == Interpolation::Bezier) {
      f.inTime = f.outTime = -1;  // marks default handles, set below
    }
    track.keys.push_back(f);
  }
  // Bezier keys without handles ease in and out: flat handles a third of the way to the neighbours.
  if (track.interpolation == Interpolation::Bezier)
    for (size_t k = 0; k < track.keys.size(); ++k) {
      Keyframe<N>& f = track.keys[k];
      if (!(f.inTime == -1 && f.outTime == -1)) continue;
      f.inTime = k > 0 ? (track.keys[k - 1].time - f.time) / 3 : 0;
      f.outTime = k + 1 < track.keys.size() ? (track.keys[k + 1].time - f.time) / 3 : 0;
      f.inTangent = f.outTangent = {};
    }
  return track;
}

Point3 toPoint(const Vec3f& v) { return {v.x, v.y, v.z}; }

PathMotion readPath(const Node& node, const ObjectReader& o) {
  PathMotion motion;
  const std::string curve = o.get("curve").choice({"bezier", "bspline"}, "path curve");
  const Node points = o.get("points");
  points.expectArray();
  std::vector<Point3> controls;
  for (size_t i = 0; i < points.size(); ++i) controls.push_back(toPoint(points.element(i).vec3()));
  try {
    motion.path = std::make_shared<CubicPath>(curve == "bezier" ? PathKind::Bezier : PathKind::BSpline, controls);
  } catch (const InputError& e) {
    points.fail(e.problem());
  }
  if (!(motion.path->length() > 0)) points.fail("the path has zero length; expected distinct control points");
  motion.t0 = o.has("t0") ? o.get("t0").number() : 0.0;
  motion.t1 = o.get("t1").number();
  if (!(motion.t1 > motion.t0)) node.fail("\"t1\" must be later than \"t0\"");
  motion.extrapolation = readExtrapolation(o);
  return motion;
}

Track<3> readSpacetime(const Node& node, const ObjectReader& o) {
  SpacetimeProblem p;
  const Vec3f from = o.get("from").vec3(), to = o.get("to").vec3();
  p.from = {from.x, from.y, from.z};
  p.to = {to.x, to.y, to.z};
  if (auto v = o.optional("t0")) p.t0 = v->number();
  p.t1 = o.get("t1").number();
  if (!(p.t1 > p.t0)) node.fail("\"t1\" must be later than \"t0\"");
  if (auto v = o.optional("mass")) p.mass = v->number(1e-12, 1e12);
  if (auto v = o.optional("gravity")) {
    const Vec3f g = v->vec3();
    p.gravity = {g.x, g.y, g.z};
  }
  if (auto v = o.optional("steps")) p.steps = int(v->integer(4, 4096));
  SpacetimeMotion motion;
  try {
    motion = planSpacetimeMotion(p);
  } catch (const InputError& e) {
    node.fail(e.problem());
  }
  Track<3> track;
  track.interpolation = Interpolation::CatmullRom;
  for (size_t i = 0; i < motion.times.size(); ++i) {
    Keyframe<3> k;
    k.time = motion.times[i];
    k.value = motion.positions[i];
    track.keys.push_back(k);
  }
  return track;
}

// A position-like channel: a track, {"type": "path", …} or {"type": "spacetime", …}.
Vec3Curve readVec3Curve(const Node& node, const Vec3f& still) {
  Vec3Curve curve;
  curve.constant = still;
  node.expectObject();
  if (!node.value().contains("type")) {
    curve.track = readTrack<3>(node, "vector");
    return curve;
  }
  const std::string type = node.member("type").choice({"path", "spacetime"}, "motion type");
  if (type == "path") {
    ObjectReader o(node, {"type", "curve", "points", "t0", "t1", "extrapolation"});
    o.finish();
    curve.path = readPath(node, o);
  } else {
    ObjectReader o(node, {"type", "from", "to", "t0", "t1", "mass", "gravity", "steps"});
    o.finish();
    curve.track = readSpacetime(node, o);
  }
  return curve;
}

// Scale keys take a number (uniform) or [x, y, z]; none may be zero.
Track<3> readScaleTrack(const Node& node) {
  // Uniform values are widened in place so that the generic reader sees vectors.
  ObjectReader o(node, {"interpolation", "extrapolation", "keys"});
  o.finish();
  const Node keys = o.get("keys");
  keys.expectArray();
  for (size_t k = 0; k < keys.size(); ++k) {
    const Node key = keys.element(k);
    key.expectArray();
    if (key.size() >= 2 && key.element(1).value().is_number())
      key.element(1).fail("expected [x, y, z] (write a uniform scale s as [s, s, s])");
  }
  Track<3> track = readTrack<3>(node, "scale");
  for (size_t k = 0; k < track.keys.size(); ++k)
    for (double s : track.keys[k].value)
      if (s == 0) keys.element(k).element(1).fail("scale must be non-zero on every axis");
  return track;
}

RotationCurve readRotationTrack(const Node& node, const Quaternion& still) {
  RotationCurve r;
  r.constant = still;
  node.expectObject();
  if (node.value().contains("type")) {
    const std::string type = node.member("type").choice({"follow_path", "look_at"}, "orientation");
    if (type == "follow_path") {
      ObjectReader o(node, {"type"});
      o.finish();
      r.kind = RotationCurve::Kind::FollowPath;
    } else {
      ObjectReader o(node, {"type", "target"});
      o.finish();
      r.kind = RotationCurve::Kind::LookAt;
      r.target = o.get("target").vec3();
    }
    return r;
  }
  ObjectReader o(node, {"interpolation", "extrapolation", "keys"});
  o.finish();
  r.kind = RotationCurve::Kind::Keys;
  if (auto i = o.optional("interpolation")) {
    const std::string name = i->choice({"step", "slerp", "squad"}, "rotation interpolation");
    r.interpolation = name == "step" ? RotationInterpolation::Step
                      : name == "slerp" ? RotationInterpolation::Slerp
                                        : RotationInterpolation::Squad;
  }
  r.extrapolation = readExtrapolation(o);
  const Node keys = o.get("keys");
  keys.expectArray();
  if (keys.size() == 0) keys.fail("a rotation track needs at least one key");
  for (size_t k = 0; k < keys.size(); ++k) {
    const Node key = keys.element(k);
    key.expectArray();
    if (key.size() != 2) key.fail("expected [time, rotation]");
    const double t = key.element(0).number();
    if (!r.times.empty() && !(t > r.times.back())) key.element(0).fail("key times must increase strictly");
    r.times.push_back(t);
    r.keys.push_back(readRotation(key.element(1)));
  }
  return r;
}

}  // namespace

Quaternion readRotation(const Node& node) {
  node.expectObject();
  if (node.value().contains("quaternion")) {
    ObjectReader q(node, {"quaternion"});
    q.finish();
    const Node qn = q.get("quaternion");
    qn.expectArray();
    if (qn.size() != 4) qn.fail("expected 4 numbers [w, x, y, z]");
    Quaternion r{qn.element(0).number(), qn.element(1).number(), qn.element(2).number(), qn.element(3).number()};
    if (!(r.norm() > 1e-12)) qn.fail("quaternion is zero; expected a unit quaternion");
    return r.normalized();
  }
  ObjectReader ax(node, {"axis", "angle"});
  ax.finish();
  const Vec3f axis = ax.get("axis").vec3();
  if (!(length(axis) > 0)) ax.get("axis").fail("rotation axis is zero; expected a non-zero vector");
  return Quaternion::fromAxisAngle(axis, ax.get("angle").number() * M_PI / 180.0);
}

TransformLayer readObjectAnimation(const Node& node, const TransformParts& still) {
  TransformLayer layer;
  layer.translate.constant = still.translate;
  layer.rotate.constant = still.rotate;
  layer.scale.constant = still.scale;
  node.expectObject();
  if (node.value().contains("type")) {
    // Shorthands: {"type": "path", …, "orient": …} and {"type": "spacetime", …} move the object's
    // origin; its static rotation and scale stay.
    const std::string type = node.member("type").choice({"path", "spacetime"}, "animation type");
    if (type == "path") {
      ObjectReader o(node, {"type", "curve", "points", "t0", "t1", "extrapolation", "orient"});
      o.finish();
      layer.translate.path = readPath(node, o);
      if (auto orient = o.optional("orient")) {
        if (orient->value().is_string()) {
          if (orient->choice({"frame", "none"}, "orientation") == "frame") layer.rotate.kind = RotationCurve::Kind::FollowPath;
        } else {
          ObjectReader l(*orient, {"look_at"});
          l.finish();
          layer.rotate.kind = RotationCurve::Kind::LookAt;
          layer.rotate.target = l.get("look_at").vec3();
        }
      }
    } else {
      ObjectReader o(node, {"type", "from", "to", "t0", "t1", "mass", "gravity", "steps"});
      o.finish();
      layer.translate.track = readSpacetime(node, o);
    }
  } else {
    ObjectReader o(node, {"translate", "rotate", "scale"});
    o.finish();
    if (auto t = o.optional("translate")) layer.translate = readVec3Curve(*t, still.translate);
    if (auto r = o.optional("rotate")) layer.rotate = readRotationTrack(*r, still.rotate);
    if (auto s = o.optional("scale")) layer.scale.track = readScaleTrack(*s);
    if (layer.rotate.kind == RotationCurve::Kind::FollowPath && !layer.translate.path)
      o.get("rotate").fail("\"follow_path\" needs a \"translate\" of type \"path\"");
  }
  if (layer.rotate.kind == RotationCurve::Kind::FollowPath || layer.rotate.kind == RotationCurve::Kind::LookAt)
    layer.base = still.rotate;
  return layer;
}

CameraMotion readCameraAnimation(const Node& node, const Camera& still) {
  ObjectReader o(node, {"position", "look_at", "up", "fov_y", "aperture_radius", "focus_distance"});
  o.finish();
  CameraMotion m;
  m.position.constant = still.position;
  m.lookAt.constant = still.lookAt;
  m.up.constant = still.up;
  if (auto v = o.optional("position")) m.position = readVec3Curve(*v, still.position);
  if (auto v = o.optional("look_at")) {
    if (v->value().is_object() && v->value().contains("type") && v->value()["type"] == "along_path") {
      ObjectReader a(*v, {"type"});
      a.finish();
      if (!m.position.path) v->fail("\"along_path\" needs a \"position\" of type \"path\"");
      m.lookAlongPath = true;
    } else {
      m.lookAt = readVec3Curve(*v, still.lookAt);
    }
  }
  if (auto v = o.optional("up")) m.up.track = readTrack<3>(*v, "up");
  auto scalar = [&](const char* key, ScalarCurve& curve, double lo, double hi, const char* range) {
    auto v = o.optional(key);
    if (!v) return;
    curve.track = readTrack<1>(*v, key);
    const Node keys = v->member("keys");
    for (size_t k = 0; k < curve.track->keys.size(); ++k) {
      const double x = curve.track->keys[k].value[0];
      if (!(x > lo && x < hi)) keys.element(k).element(1).fail(std::string("expected ") + range);
    }
  };
  scalar("fov_y", m.fovY, 0, 180, "a field of view strictly between 0 and 180 degrees");
  scalar("aperture_radius", m.apertureRadius, -1e-300, 1e6, "a radius ≥ 0");
  scalar("focus_distance", m.focusDistance, 0, 1e30, "a distance > 0");
  return m;
}

LightMotion readLightAnimation(const Node& node, const Light& still) {
  ObjectReader o(node, {"position", "direction", "intensity"});
  o.finish();
  LightMotion m;
  // A quad light's "position" is its centre: it moves with its edges as they are.
  const bool positioned = still.type == LightType::Point || still.type == LightType::Spot ||
                          still.type == LightType::Sphere || still.type == LightType::Quad;
  const bool directed = still.type == LightType::Directional || still.type == LightType::Spot;
  if (auto v = o.optional("position")) {
    if (!positioned) v->fail("only point, spot, sphere and quad lights have an animated \"position\"");
    m.position = readTrack<3>(*v, "position");
  }
  if (auto v = o.optional("direction")) {
    if (!directed) v->fail("only directional and spot lights have an animated \"direction\"");
    m.direction = readTrack<3>(*v, "direction");
  }
  if (auto v = o.optional("intensity")) m.intensity = readTrack<3>(*v, "intensity");
  return m;
}

MaterialMotion readMaterialAnimation(const Node& node) {
  ObjectReader o(node, {"ka", "kd", "ks", "emission"});
  o.finish();
  MaterialMotion m;
  if (auto v = o.optional("ka")) m.ka = readTrack<3>(*v, "colour");
  if (auto v = o.optional("kd")) m.kd = readTrack<3>(*v, "colour");
  if (auto v = o.optional("ks")) m.ks = readTrack<3>(*v, "colour");
  if (auto v = o.optional("emission")) m.emission = readTrack<3>(*v, "colour");
  return m;
}

}  // namespace geri::detail
