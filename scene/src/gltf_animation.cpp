#include "gltf_animation.h"

// Debian ships tinygltf as a shared library with the implementation compiled in.
#include <tiny_gltf.h>

#include <array>
#include <string>

namespace geri::detail {

namespace {

using gltf::AccessorUse;
using gltf::AccessorValues;
using gltf::IntegerNormalization;

// One sampler's keys: the times and the output elements (for CUBICSPLINE three per key:
// in-tangent, value, out-tangent).
struct SamplerKeys {
  std::vector<double> times;
  AccessorValues output;
  std::string interpolation;  // STEP, LINEAR or CUBICSPLINE
};

template <int N>
std::array<double, N> outputElement(const AccessorValues& output, size_t element) {
  std::array<double, N> v{};
  for (int c = 0; c < N; ++c) v[size_t(c)] = output.at(element, c);
  return v;
}

// Translation and scale: a track with the sampler's interpolation; CUBICSPLINE tangents are
// value per second, as Interpolation::Hermite takes them.
Track<3> vec3Track(const SamplerKeys& keys) {
  Track<3> track;
  const bool cubic = keys.interpolation == "CUBICSPLINE";
  track.interpolation = cubic ? Interpolation::Hermite
                        : keys.interpolation == "STEP" ? Interpolation::Step
                                                       : Interpolation::Linear;
  for (size_t k = 0; k < keys.times.size(); ++k) {
    Keyframe<3> key;
    key.time = keys.times[k];
    if (cubic) {
      key.inTangent = outputElement<3>(keys.output, 3 * k);
      key.value = outputElement<3>(keys.output, 3 * k + 1);
      key.outTangent = outputElement<3>(keys.output, 3 * k + 2);
    } else {
      key.value = outputElement<3>(keys.output, k);
    }
    track.keys.push_back(key);
  }
  return track;
}

// (x, y, z, w) from the file into geri's (w, x, y, z) component order.
std::array<double, 4> wxyz(const std::array<double, 4>& xyzw) { return {xyzw[3], xyzw[0], xyzw[1], xyzw[2]}; }

// Rotation: keys slerped (LINEAR), held (STEP), or a Hermite spline on the components with the
// file's tangents, normalised after evaluation (CUBICSPLINE), as the spec defines them.
RotationCurve rotationCurve(const SamplerKeys& keys, const Quaternion& nodeRotation) {
  RotationCurve curve;
  curve.kind = RotationCurve::Kind::Keys;
  curve.constant = nodeRotation;
  curve.times = keys.times;
  const bool cubic = keys.interpolation == "CUBICSPLINE";
  curve.interpolation = cubic ? RotationInterpolation::CubicSpline
                        : keys.interpolation == "STEP" ? RotationInterpolation::Step
                                                       : RotationInterpolation::Slerp;
  if (cubic) curve.cubic = Track<4>{Interpolation::Hermite, Extrapolation::Hold, {}};
  for (size_t k = 0; k < keys.times.size(); ++k) {
    const size_t valueElement = cubic ? 3 * k + 1 : k;
    const std::array<double, 4> q = wxyz(outputElement<4>(keys.output, valueElement));
    curve.keys.push_back(Quaternion{q[0], q[1], q[2], q[3]}.normalized());
    if (cubic) {
      Keyframe<4> key;
      key.time = keys.times[k];
      key.inTangent = wxyz(outputElement<4>(keys.output, 3 * k));
      key.value = q;
      key.outTangent = wxyz(outputElement<4>(keys.output, 3 * k + 2));
      curve.cubic->keys.push_back(key);
    }
  }
  return curve;
}

SamplerKeys readSampler(const GltfFile& file, size_t animation, int samplerIndex, const std::string& channelName,
                        const std::string& path) {
  const tinygltf::Animation& a = file.model.animations[animation];
  file.checkIndex(samplerIndex, a.samplers.size(), channelName, "sampler");
  const tinygltf::AnimationSampler& sampler = a.samplers[size_t(samplerIndex)];
  const std::string name = gltfIndexed(gltfIndexed("animations", animation) + ".samplers", size_t(samplerIndex));
  SamplerKeys keys;
  keys.interpolation = sampler.interpolation.empty() ? "LINEAR" : sampler.interpolation;
  if (keys.interpolation != "LINEAR" && keys.interpolation != "STEP" && keys.interpolation != "CUBICSPLINE")
    file.fail(name, "interpolation \"" + keys.interpolation + "\" is not one of \"LINEAR\", \"STEP\", \"CUBICSPLINE\"");

  const std::vector<int> floats{TINYGLTF_COMPONENT_TYPE_FLOAT};
  const AccessorValues input = gltf::readAccessor(
      file.source, sampler.input, {name, "input", TINYGLTF_TYPE_SCALAR, floats, IntegerNormalization::Forbidden, "key"});
  if (input.count == 0) file.fail(name, "has no keys");
  keys.times = input.values;
  for (size_t k = 1; k < keys.times.size(); ++k)
    if (!(keys.times[k] > keys.times[k - 1]))
      file.fail(name, "input times are not strictly increasing at key " + std::to_string(k) + " (" +
                          std::to_string(keys.times[k - 1]) + " then " + std::to_string(keys.times[k]) + ")");

  AccessorUse output{name, "output", TINYGLTF_TYPE_VEC3, floats, IntegerNormalization::Forbidden, "element"};
  if (path == "rotation") {
    output.type = TINYGLTF_TYPE_VEC4;
    output.componentTypes = {TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_COMPONENT_TYPE_BYTE,
                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, TINYGLTF_COMPONENT_TYPE_SHORT,
                             TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT};
    output.integers = IntegerNormalization::Required;
  }
  keys.output = gltf::readAccessor(file.source, sampler.output, output);
  const size_t perKey = keys.interpolation == "CUBICSPLINE" ? 3 : 1;
  if (keys.output.count != perKey * keys.times.size())
    file.fail(name, "output has " + std::to_string(keys.output.count) + " elements; expected " +
                        std::to_string(perKey * keys.times.size()) + " for " + std::to_string(keys.times.size()) + " " +
                        keys.interpolation + " keys");
  return keys;
}

}  // namespace

std::vector<GltfNodeAnimation> readGltfAnimations(GltfFile& file) {
  const tinygltf::Model& model = file.model;
  std::vector<GltfNodeAnimation> animations(model.nodes.size());
  for (size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& animation = model.animations[a];
    for (size_t c = 0; c < animation.channels.size(); ++c) {
      const tinygltf::AnimationChannel& channel = animation.channels[c];
      const std::string name = gltfIndexed(gltfIndexed("animations", a) + ".channels", c);
      if (channel.target_path == "weights") {
        file.ignored.add("morph target weights", "channel");
        continue;
      }
      if (channel.target_path != "translation" && channel.target_path != "rotation" && channel.target_path != "scale")
        file.fail(name, "target path \"" + channel.target_path +
                            "\" is not one of \"translation\", \"rotation\", \"scale\", \"weights\"");
      file.checkIndex(channel.target_node, model.nodes.size(), name, "target node");
      const SamplerKeys keys = readSampler(file, a, channel.sampler, name, channel.target_path);
      GltfNodeAnimation& target = animations[size_t(channel.target_node)];
      if (!model.nodes[size_t(channel.target_node)].matrix.empty())
        file.fail(name, "animates nodes[" + std::to_string(channel.target_node) +
                            "], which has a matrix; glTF animates only nodes given by translation, rotation, scale");
      const bool taken = channel.target_path == "translation" ? target.translation.has_value()
                         : channel.target_path == "scale"     ? target.scale.has_value()
                                                              : target.rotation.has_value();
      if (taken) {
        file.ignored.add("channels animating a property another channel animates already", "channel");
        continue;
      }
      if (channel.target_path == "translation") target.translation = vec3Track(keys);
      else if (channel.target_path == "scale") target.scale = vec3Track(keys);
      else target.rotation = rotationCurve(keys, Quaternion{});
    }
  }
  return animations;
}

}  // namespace geri::detail
