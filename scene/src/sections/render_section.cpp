#include "sections/render_section.h"

#include "geri/core/builtin_aovs.h"

#include <algorithm>

namespace geri::detail {

namespace {

// Limits that catch absurd values before they cost memory or time; generous for real use.
constexpr int kMaxImageSide = 32768;
constexpr int64_t kMaxPixels = int64_t(1) << 28;
constexpr int kMaxSpp = 1 << 20;
constexpr int kMaxDepth = 64;
constexpr int kMaxFrame = 9999999;
// Two Cryptomatte AOVs of 16 ranks fill the film's 64 AOV channels; 6 is the specification's
// suggestion, and more than a few ranks rarely hold any coverage.
constexpr int kMaxCryptomatteLevels = 16;

const std::vector<std::string>& aovChoices() {
  static const std::vector<std::string> names = builtinAovNames();
  return names;
}

}  // namespace

FeatureLines readFeatureLines(const Node& node) {
  ObjectReader o(node, {"silhouette", "boundary", "crease", "suggestive", "ridge", "valley"});
  o.finish();
  FeatureLines lines;
  // Each kind: {"color", "width"} and the kind's own threshold key, if it has one.
  auto style = [&](const char* kind, FeatureLineStyle& s, const char* thresholdKey, float* threshold, double lo,
                   double hi) {
    auto k = o.optional(kind);
    if (!k) return;
    std::vector<std::string> keys{"color", "width"};
    if (thresholdKey) keys.push_back(thresholdKey);
    ObjectReader ko(*k, keys);
    ko.finish();
    s.enabled = true;
    if (auto v = ko.optional("color")) s.color = v->colour();
    if (auto v = ko.optional("width")) s.width = float(v->number(0.1, 64));
    if (thresholdKey)
      if (auto v = ko.optional(thresholdKey)) *threshold = float(v->number(lo, hi));
  };
  style("silhouette", lines.silhouette, nullptr, nullptr, 0, 0);
  style("boundary", lines.boundary, nullptr, nullptr, 0, 0);
  style("crease", lines.crease, "crease_angle", &lines.creaseAngle, 0, 180);
  style("suggestive", lines.suggestive, "threshold", &lines.suggestiveThreshold, 0, 1e6);
  style("ridge", lines.ridge, "threshold", &lines.ridgeThreshold, 0, 1e6);
  style("valley", lines.valley, "threshold", &lines.valleyThreshold, 0, 1e6);
  return lines;
}

void readRenderSection(const Node& node, const SceneFile& file, RenderSettings& r, AttributeAovs& attributeAovs) {
  ObjectReader o(node, {"width", "height", "spp", "max_depth", "light_samples", "seed", "output", "preview", "aovs",
                        "cryptomatte_levels", "filter", "pixel_type", "bvh", "frames", "shutter", "lines"});
  o.finish();
  if (auto v = o.optional("width")) r.width = int(v->integer(1, kMaxImageSide));
  if (auto v = o.optional("height")) r.height = int(v->integer(1, kMaxImageSide));
  if (int64_t(r.width) * r.height > kMaxPixels)
    node.fail(std::to_string(r.width) + "x" + std::to_string(r.height) + " is too many pixels; expected at most " +
              std::to_string(kMaxPixels));
  if (auto v = o.optional("spp")) r.spp = int(v->integer(1, kMaxSpp));
  if (auto v = o.optional("light_samples")) r.lightSamples = int(v->integer(1, 4096));
  if (auto v = o.optional("max_depth")) r.maxDepth = int(v->integer(0, kMaxDepth));
  if (auto v = o.optional("seed")) r.seed = v->unsignedInteger();
  if (auto v = o.optional("lines")) r.lines = readFeatureLines(*v);
  if (auto v = o.optional("output")) r.output = file.resolve(v->nonEmptyString());
  if (auto v = o.optional("preview")) r.preview = file.resolve(v->nonEmptyString());
  if (auto v = o.optional("aovs")) {
    v->expectArray();
    for (size_t i = 0; i < v->size(); ++i) {
      const Node e = v->element(i);
      const std::string name = e.string();
      if (name.empty()) e.fail("an AOV name is empty");
      if (std::find(r.aovs.begin(), r.aovs.end(), name) != r.aovs.end()) e.fail("AOV \"" + name + "\" is listed twice");
      // Names that are not built in are mesh attributes, checked once the objects are loaded.
      if (std::find(aovChoices().begin(), aovChoices().end(), name) == aovChoices().end())
        attributeAovs.push_back({name, e});
      r.aovs.push_back(name);
    }
  }
  if (auto v = o.optional("cryptomatte_levels")) r.cryptomatteLevels = int(v->integer(1, kMaxCryptomatteLevels));
  if (auto v = o.optional("filter")) {
    const std::string f = v->string();
    const std::vector<std::string> choices{"box", "tent", "gaussian"};
    if (f == "box") r.filter = PixelFilter::Box;
    else if (f == "tent") r.filter = PixelFilter::Tent;
    else if (f == "gaussian") r.filter = PixelFilter::Gaussian;
    else v->fail("unknown filter \"" + f + "\"" + didYouMean(f, choices) + "; expected one of " + joinQuoted(choices));
  }
  if (auto v = o.optional("bvh")) {
    const std::string b = v->string();
    const std::vector<std::string> choices{"auto", "fast", "compact"};
    if (b == "auto") r.bvh = RenderSettings::BvhLayout::Auto;
    else if (b == "fast") r.bvh = RenderSettings::BvhLayout::Fast;
    else if (b == "compact") r.bvh = RenderSettings::BvhLayout::Compact;
    else v->fail("unknown bvh layout \"" + b + "\"" + didYouMean(b, choices) + "; expected one of " + joinQuoted(choices));
  }
  if (auto v = o.optional("frames")) {
    ObjectReader f(*v, {"start", "end", "step", "fps"});
    f.finish();
    if (auto x = f.optional("start")) r.frames.start = int(x->integer(0, kMaxFrame));
    r.frames.end = r.frames.start;
    if (auto x = f.optional("end")) r.frames.end = int(x->integer(0, kMaxFrame));
    if (auto x = f.optional("step")) r.frames.step = int(x->integer(1, kMaxFrame));
    if (auto x = f.optional("fps")) r.fps = x->number(1e-6, 1e6);
    if (r.frames.end < r.frames.start) v->fail("\"end\" comes before \"start\"; expected start ≤ end");
  }
  if (auto v = o.optional("shutter")) {
    v->expectArray();
    if (v->size() != 2) v->fail("expected [open, close] in frames (e.g. [0, 0.5] for a half-frame shutter)");
    r.shutterOpen = float(v->element(0).number(-1, 1));
    r.shutterClose = float(v->element(1).number(-1, 1));
    if (r.shutterClose < r.shutterOpen) v->fail("the shutter closes before it opens; expected open ≤ close");
  }
  if (auto v = o.optional("pixel_type")) {
    const std::string t = v->string();
    if (t == "half") r.pixelType = ExrPixelType::Half;
    else if (t == "float") r.pixelType = ExrPixelType::Float;
    else v->fail("unknown pixel type \"" + t + "\"; expected \"half\" or \"float\"");
  }
}

void checkAttributeAovs(const Scene& scene, const AttributeAovs& attributeAovs) {
  for (const auto& [name, node] : attributeAovs) {
    int components = 0;
    std::vector<std::string> known;
    for (const Object& object : scene.objects) {
      for (const VertexAttribute& a : object.mesh.vertexAttributes) {
        if (std::find(known.begin(), known.end(), a.name) == known.end()) known.push_back(a.name);
        if (a.name != name) continue;
        if (components != 0 && components != a.components)
          node.fail("AOV \"" + name + "\" has " + std::to_string(components) + " components on one object and " +
                    std::to_string(a.components) + " on " + object.name);
        components = a.components;
      }
    }
    if (components == 0) {
      std::vector<std::string> choices = aovChoices();
      choices.insert(choices.end(), known.begin(), known.end());
      node.fail("unknown AOV \"" + name + "\"" + didYouMean(name, choices) + ": it is not built in (" +
                joinQuoted(aovChoices()) + ") and no object's mesh has a vertex attribute of that name" +
                (known.empty() ? std::string(" (a {\"op\": \"curvature\"} geometry step adds curvature attributes)")
                               : "; the meshes have " + joinQuoted(known)));
    }
  }
}

}  // namespace geri::detail
