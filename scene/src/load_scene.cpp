#include "geri/scene/load_scene.h"

#include "geri/core/error.h"
#include "geri/core/cubic_basis.h"
#include "geri/geometry/mesh_io.h"
#include "geri/geometry/curvature.h"
#include "geri/geometry/mesh_ops.h"
#include "geri/geometry/patches.h"
#include "geri/geometry/point_cloud.h"
#include "geri/geometry/shapes.h"
#include "gltf_import.h"
#include "geometry_cache.h"
#include "geometry_ops_internal.h"
#include "animation_reader.h"
#include "json_reader.h"
#include "object_mesh.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

namespace geri {

namespace {

using detail::childPath;
using detail::didYouMean;
using detail::elementPath;
using detail::GltfInclude;
using detail::importGltf;
using detail::joinQuoted;
using detail::JsonDocument;
using detail::Node;
using detail::ObjectReader;

// Limits that catch absurd values before they cost memory or time; generous for real use.
constexpr int kMaxImageSide = 32768;
constexpr int64_t kMaxPixels = int64_t(1) << 28;
constexpr int kMaxSpp = 1 << 20;
constexpr int kMaxDepth = 64;
constexpr int kMaxFrame = 9999999;


namespace fs = std::filesystem;

std::string readTextFile(const std::string& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (ec && ec != std::errc::no_such_file_or_directory)
    throw InputError({path, 0, 0, ""}, "cannot read the file: " + ec.message());  // a symlink loop, say
  if (!fs::exists(status)) throw InputError({path, 0, 0, ""}, "file does not exist");
  if (fs::is_directory(path, ec)) throw InputError({path, 0, 0, ""}, "is a directory; expected a scene file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path, 0, 0, ""}, "cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError({path, 0, 0, ""}, "read error");
  return buffer.str();
}

const std::vector<std::string> kTopLevelKeys{"version", "render", "camera", "ambient", "background", "materials",
                                             "lights",  "objects", "include"};

const std::vector<std::string>& aovChoices() {
  static const std::vector<std::string> names{"Z", "N", "albedo", "objectId"};
  return names;
}

class SceneLoader {
 public:
  SceneLoader(const std::string& text, const std::string& path, const SceneOptions& options = {})
      : file_(path), options_(options) {
    doc_ = detail::parseJsonDocument(text, path);
    baseDir_ = fs::path(path).parent_path();
  }

  Scene load() {
    Scene scene;
    scene.file = file_;
    Node root(doc_, file_, doc_.root, "");
    if (!doc_.root.is_object()) root.fail("the scene must be a JSON object");
    ObjectReader top(root, kTopLevelKeys);
    top.finish();
    if (auto v = top.optional("version")) v->integer(1, 1);
    if (auto r = top.optional("render")) readRender(*r, scene.render);
    if (options_.overrideRender) options_.overrideRender(scene.render);
    if (auto c = top.optional("camera")) readCamera(*c, scene.camera, scene.cameraMotion);
    if (auto a = top.optional("ambient")) scene.ambient = a->colour();
    if (auto b = top.optional("background")) scene.background = b->colour();
    if (auto m = top.optional("materials")) readMaterials(*m, scene);
    if (auto l = top.optional("lights")) readLights(*l, scene);
    // Objects come from "objects", from glTF includes, or both.
    if (top.has("objects") || !top.has("include")) readObjects(top.get("objects"), scene);
    if (auto i = top.optional("include")) readIncludes(*i, scene, top.has("camera"));
    checkObjectLights(scene);
    checkAttributeAovs(scene);
    checkVisualizations(scene);
    if (scene.render.output.empty()) scene.render.output = resolve(fs::path(file_).stem().string() + ".exr");
    return scene;
  }

  RenderSettings loadRenderSettings() {
    RenderSettings render;
    Node root(doc_, file_, doc_.root, "");
    if (!doc_.root.is_object()) root.fail("the scene must be a JSON object");
    ObjectReader top(root, kTopLevelKeys);
    top.finish();
    if (auto v = top.optional("version")) v->integer(1, 1);
    if (auto r = top.optional("render")) readRender(*r, render);
    if (render.output.empty()) render.output = resolve(fs::path(file_).stem().string() + ".exr");
    return render;
  }

 private:
  // An "object" light names a mesh or sphere object whose materials emit.
  void checkObjectLights(Scene& scene) const {
    for (const auto& [lightIndex, node] : objectLights_) {
      const std::string name = node.nonEmptyString();
      auto it = std::find_if(scene.objects.begin(), scene.objects.end(), [&](const Object& o) { return o.name == name; });
      if (it == scene.objects.end()) {
        std::vector<std::string> names;
        for (const Object& o : scene.objects) names.push_back(o.name);
        node.fail("no object is named \"" + name + "\"" + didYouMean(name, names));
      }
      if (it->kind == ShapeKind::Curve) node.fail("object \"" + name + "\" is a curve; only meshes and spheres can be lights");
      bool emits = false;
      auto emitting = [&](int m) { const Vec3f& e = scene.materials[size_t(m)].emission; return e.x > 0 || e.y > 0 || e.z > 0; };
      if (it->kind == ShapeKind::Sphere) emits = emitting(it->material);
      for (int32_t m : it->mesh.triangleMaterials) emits = emits || emitting(m);
      if (!emits) node.fail("object \"" + name + "\" emits nothing; give its material an \"emission\" to make it a light");
      scene.lights[lightIndex].object = int(it - scene.objects.begin());
    }
  }

  // Every attribute AOV must exist on some mesh, with one component count.
  void checkAttributeAovs(const Scene& scene) const {
    for (const auto& [name, node] : attributeAovs_) {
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

  // Every object a false-colour material is used on must carry its attribute as a scalar; the
  // range, where not given, is taken from the values on those objects.
  void checkVisualizations(Scene& scene) const {
    for (const auto& [index, node] : visualizeNodes_) {
      Material& material = scene.materials[size_t(index)];
      const std::string& name = material.visualize.attribute;
      std::vector<float> values;
      bool used = false;
      for (const Object& object : scene.objects) {
        const bool usesIt = object.material == index ||
                            std::find(object.mesh.triangleMaterials.begin(), object.mesh.triangleMaterials.end(), index) !=
                                object.mesh.triangleMaterials.end();
        if (!usesIt) continue;
        used = true;
        if (object.kind == ShapeKind::Sphere)
          node.fail("material \"" + material.name + "\" shows the attribute \"" + name + "\", but object \"" +
                    object.name + "\" is an exact sphere without vertex attributes; use a mesh");
        const VertexAttribute* attribute = nullptr;
        const VertexAttribute* valid = nullptr;
        for (const VertexAttribute& a : object.mesh.vertexAttributes) {
          if (a.name == name) attribute = &a;
          if (a.name == curvature_names::kValid) valid = &a;
        }
        if (!attribute)
          node.fail("material \"" + material.name + "\" shows the attribute \"" + name + "\", which object \"" +
                    object.name + "\"'s mesh does not have (a {\"op\": \"curvature\"} geometry step adds curvature attributes)");
        if (attribute->components != 1)
          node.fail("material \"" + material.name + "\" shows \"" + name + "\", which has " +
                    std::to_string(attribute->components) + " components; expected a scalar attribute");
        for (size_t v = 0; v < attribute->values.size(); ++v) {
          if (valid && valid->values[v] == 0.0f) continue;
          if (std::isfinite(attribute->values[v])) values.push_back(attribute->values[v]);
        }
      }
      if (!used || explicitRange_.count(index) || values.empty()) continue;
      // The automatic range ignores the extreme 2 % on each side (lone spikes at creases and
      // corners would otherwise wash the rest out): symmetric about 0 for the diverging map.
      auto quantile = [&](double q) {
        const size_t k = std::min(values.size() - 1, size_t(q * double(values.size() - 1)));
        std::nth_element(values.begin(), values.begin() + ptrdiff_t(k), values.end());
        return values[k];
      };
      float low, high;
      if (material.visualize.colormap == Colormap::Diverging) {
        for (float& v : values) v = std::fabs(v);
        high = quantile(0.98);
        low = -high;
      } else {
        low = quantile(0.02);
        high = quantile(0.98);
      }
      if (!(high > low)) high = low + 1;
      material.visualize.low = low;
      material.visualize.high = high;
    }
  }

  std::string resolve(const std::string& relative) const {
    const fs::path p(relative);
    return p.is_absolute() ? p.string() : (baseDir_ / p).lexically_normal().string();
  }

  void readRender(const Node& node, RenderSettings& r) {
    ObjectReader o(node, {"width", "height", "spp", "max_depth", "light_samples", "seed", "output", "preview", "aovs",
                          "filter", "pixel_type", "frames", "shutter"});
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
    if (auto v = o.optional("output")) r.output = resolve(v->nonEmptyString());
    if (auto v = o.optional("preview")) r.preview = resolve(v->nonEmptyString());
    if (auto v = o.optional("aovs")) {
      v->expectArray();
      for (size_t i = 0; i < v->size(); ++i) {
        const Node e = v->element(i);
        const std::string name = e.string();
        if (name.empty()) e.fail("an AOV name is empty");
        if (std::find(r.aovs.begin(), r.aovs.end(), name) != r.aovs.end()) e.fail("AOV \"" + name + "\" is listed twice");
        // Names that are not built in are mesh attributes, checked once the objects are loaded.
        if (std::find(aovChoices().begin(), aovChoices().end(), name) == aovChoices().end())
          attributeAovs_.push_back({name, e});
        r.aovs.push_back(name);
      }
    }
    if (auto v = o.optional("filter")) {
      const std::string f = v->string();
      const std::vector<std::string> choices{"box", "tent", "gaussian"};
      if (f == "box") r.filter = PixelFilter::Box;
      else if (f == "tent") r.filter = PixelFilter::Tent;
      else if (f == "gaussian") r.filter = PixelFilter::Gaussian;
      else v->fail("unknown filter \"" + f + "\"" + didYouMean(f, choices) + "; expected one of " + joinQuoted(choices));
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

  void readCamera(const Node& node, Camera& c, CameraMotion& motion) {
    ObjectReader o(node, {"position", "look_at", "up", "fov_y", "aperture_radius", "focus_distance", "animation"});
    o.finish();
    if (auto v = o.optional("aperture_radius")) c.apertureRadius = float(v->number(0, 1e6));
    if (auto v = o.optional("focus_distance")) {
      c.focusDistance = float(v->number());
      if (!(c.focusDistance > 0)) v->fail("expected a distance > 0 (or leave it out to focus at \"look_at\")");
    }
    if (auto v = o.optional("position")) c.position = v->vec3();
    if (auto v = o.optional("look_at")) c.lookAt = v->vec3();
    if (auto v = o.optional("up")) c.up = v->vec3();
    if (auto v = o.optional("fov_y")) {
      c.fovY = float(v->number());
      if (!(c.fovY > 0 && c.fovY < 180)) v->fail("field of view must lie strictly between 0 and 180 degrees");
    }
    const Vec3f forward = c.lookAt - c.position;
    if (!(length(forward) > 0)) node.fail("\"position\" and \"look_at\" are the same point; expected distinct points");
    if (!(length(cross(forward, c.up)) > 1e-6f * length(forward) * length(c.up)))
      node.fail("\"up\" is zero or parallel to the viewing direction; expected a vector across it");
    if (auto a = o.optional("animation")) motion = detail::readCameraAnimation(*a, c);
  }

  void readMaterials(const Node& node, Scene& scene) {
    node.expectObject();
    for (auto it = node.value().begin(); it != node.value().end(); ++it) {
      const Node m = node.member(it.key());
      ObjectReader o(m, {"ka", "kd", "ks", "shininess", "emission", "reflectivity", "transparency", "ior", "opacity",
                         "kd_texture", "ks_texture", "emission_texture", "normal_texture", "bump_texture",
                         "bump_scale", "wrap", "visualize", "range", "colormap", "legend", "animation"});
      o.finish();
      Material mat;
      mat.name = it.key();
      TextureWrap wrap = TextureWrap::Repeat;
      if (auto v = o.optional("wrap")) {
        const std::string w = v->choice({"repeat", "clamp", "mirror"}, "wrap mode");
        wrap = w == "repeat" ? TextureWrap::Repeat : w == "clamp" ? TextureWrap::Clamp : TextureWrap::Mirror;
      }
      auto texture = [&](const char* key, bool colour = true) {
        const Node t = m.member(key);
        Texture tex;
        tex.path = resolve(t.nonEmptyString());
        tex.colour = colour;
        tex.wrap = wrap;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(tex.path, ec))
          t.fail("texture file \"" + tex.path + "\" does not exist or is not a file");
        for (size_t i = 0; i < scene.textures.size(); ++i)
          if (scene.textures[i].path == tex.path && scene.textures[i].colour == tex.colour && scene.textures[i].wrap == tex.wrap)
            return int(i);
        scene.textures.push_back(tex);
        return int(scene.textures.size() - 1);
      };
      if (o.has("kd_texture")) {
        mat.kdTexture = texture("kd_texture");
        mat.kd = Vec3f(1.0f);
      }
      if (o.has("ks_texture")) {
        mat.ksTexture = texture("ks_texture");
        mat.ks = Vec3f(1.0f);
      }
      if (o.has("emission_texture")) {
        mat.emissionTexture = texture("emission_texture");
        mat.emission = Vec3f(1.0f);
      }
      if (o.has("normal_texture")) mat.normalTexture = texture("normal_texture", false);
      if (o.has("bump_texture")) mat.bumpTexture = texture("bump_texture", false);
      if (auto v = o.optional("bump_scale")) {
        if (mat.bumpTexture < 0) v->fail("\"bump_scale\" belongs to a material with a \"bump_texture\"");
        mat.bumpScale = float(v->number(-1e6, 1e6));
      }
      if (o.has("wrap") && !mat.textured())
        m.member("wrap").fail("\"wrap\" belongs to a material with a texture");
      if (auto v = o.optional("kd")) mat.kd = v->colour();
      mat.ka = mat.kd;
      if (auto v = o.optional("ka")) mat.ka = v->colour();
      if (auto v = o.optional("ks")) mat.ks = v->colour();
      if (auto v = o.optional("shininess")) mat.shininess = float(v->number(0, 1e6));
      if (auto v = o.optional("emission")) mat.emission = v->colour();
      if (auto v = o.optional("reflectivity")) mat.reflectivity = v->unitColour();
      if (auto v = o.optional("transparency")) mat.transparency = v->unitColour();
      if (auto v = o.optional("ior")) mat.ior = float(v->number(0.1, 10));
      if (auto v = o.optional("opacity")) mat.opacity = float(v->number(0, 1));
      for (int c = 0; c < 3; ++c)
        if (mat.reflectivity[c] + mat.transparency[c] > 1.0f)
          m.fail("\"reflectivity\" + \"transparency\" exceeds 1 in a channel; expected at most 1, as they split one ray's weight");
      if (auto v = o.optional("visualize")) {
        mat.visualize.attribute = v->nonEmptyString();
        visualizeNodes_.push_back({int(scene.materials.size()), m});
        if (auto c = o.optional("colormap"))
          mat.visualize.colormap =
              c->choice({"diverging", "sequential"}, "colour map") == "diverging" ? Colormap::Diverging : Colormap::Sequential;
        if (auto r = o.optional("range")) {
          r->expectArray();
          if (r->size() != 2) r->fail("expected [low, high]");
          mat.visualize.low = float(r->element(0).number());
          mat.visualize.high = float(r->element(1).number());
          if (!(mat.visualize.low < mat.visualize.high)) r->fail("expected low < high");
          explicitRange_.insert(int(scene.materials.size()));
        }
        if (auto l = o.optional("legend")) mat.visualize.legend = resolve(l->nonEmptyString());
      } else {
        if (o.has("range")) m.member("range").fail("\"range\" belongs to a \"visualize\" material");
        if (o.has("colormap")) m.member("colormap").fail("\"colormap\" belongs to a \"visualize\" material");
        if (o.has("legend")) m.member("legend").fail("\"legend\" belongs to a \"visualize\" material");
      }
      if (auto a = o.optional("animation")) {
        if (!mat.visualize.attribute.empty()) a->fail("a \"visualize\" material takes its colours from the attribute; it cannot be animated");
        scene.materialMotions.resize(scene.materials.size() + 1);
        scene.materialMotions.back() = detail::readMaterialAnimation(*a);
      }
      materialIndex_[mat.name] = int(scene.materials.size());
      scene.materials.push_back(mat);
    }
  }

  void readLights(const Node& node, Scene& scene) {
    node.expectArray();
    for (size_t i = 0; i < node.size(); ++i) {
      const Node l = node.element(i);
      l.expectObject();
      if (!l.value().contains("type")) l.fail("missing required key \"type\"");
      const Node typeNode = l.member("type");
      const std::string type = typeNode.string();
      Light light;
      if (type == "point") {
        ObjectReader o(l, {"type", "animation", "position", "intensity"});
        o.finish();
        light.type = LightType::Point;
        light.position = o.get("position").vec3();
        light.intensity = o.get("intensity").colour();
      } else if (type == "directional") {
        ObjectReader o(l, {"type", "animation", "direction", "intensity"});
        o.finish();
        light.type = LightType::Directional;
        light.direction = o.get("direction").direction();
        light.intensity = o.get("intensity").colour();
      } else if (type == "spot") {
        ObjectReader o(l, {"type", "animation", "position", "direction", "inner_angle", "outer_angle", "intensity"});
        o.finish();
        light.type = LightType::Spot;
        light.position = o.get("position").vec3();
        light.direction = o.get("direction").direction();
        light.intensity = o.get("intensity").colour();
        if (auto v = o.optional("outer_angle")) light.outerAngle = float(v->number(0, 90));
        if (auto v = o.optional("inner_angle")) light.innerAngle = float(v->number(0, 90));
        if (!(light.innerAngle <= light.outerAngle) || !(light.outerAngle > 0))
          l.fail("spot light needs 0 <= inner_angle <= outer_angle, outer_angle > 0 (degrees)");
      } else if (type == "quad") {
        ObjectReader o(l, {"type", "animation", "corner", "edge1", "edge2", "intensity"});
        o.finish();
        light.type = LightType::Quad;
        light.corner = o.get("corner").vec3();
        light.edge1 = o.get("edge1").vec3();
        light.edge2 = o.get("edge2").vec3();
        light.intensity = o.get("intensity").colour();
        const Vec3f n = cross(light.edge1, light.edge2);
        if (!(length(n) > 1e-12f * length(light.edge1) * length(light.edge2)) || !(length(n) > 0))
          l.fail("quad light edges are zero or parallel; expected two edges spanning a parallelogram");
      } else if (type == "sphere") {
        ObjectReader o(l, {"type", "animation", "position", "radius", "intensity"});
        o.finish();
        light.type = LightType::Sphere;
        light.position = o.get("position").vec3();
        light.radius = float(o.get("radius").number());
        if (!(light.radius > 0)) l.member("radius").fail("expected a radius > 0");
        light.intensity = o.get("intensity").colour();
      } else if (type == "object") {
        // Resolved once the objects are read (checkObjectLights).
        ObjectReader o(l, {"type", "object"});
        o.finish();
        light.type = LightType::Object;
        objectLights_.emplace_back(scene.lights.size(), o.get("object"));
      } else {
        const std::vector<std::string> choices{"point", "directional", "spot", "quad", "sphere", "object"};
        typeNode.fail("unknown light type \"" + type + "\"" + didYouMean(type, choices) + "; expected one of " +
                      joinQuoted(choices));
      }
      if (l.value().contains("animation")) {
        scene.lightMotions.resize(scene.lights.size() + 1);
        scene.lightMotions.back() = detail::readLightAnimation(l.member("animation"), light);
      }
      scene.lights.push_back(light);
    }
  }

  // A "transform" block; `parts`, when given, receives its translate, rotate and scale (for an
  // animation to start from) and `matrix` whether it was a matrix instead.
  Transform readTransform(const Node& node, detail::TransformParts* parts = nullptr, bool* matrix = nullptr) {
    ObjectReader o(node, {"translate", "rotate", "scale", "matrix"});
    o.finish();
    if (matrix) *matrix = o.has("matrix");
    if (auto m = o.optional("matrix")) {
      if (o.has("translate") || o.has("rotate") || o.has("scale"))
        node.fail("\"matrix\" cannot be combined with \"translate\", \"rotate\" or \"scale\"");
      m->expectArray();
      std::array<double, 16> values{};
      if (m->size() == 16) {
        for (size_t i = 0; i < 16; ++i) values[i] = m->element(i).number();
      } else if (m->size() == 4) {
        for (size_t r = 0; r < 4; ++r) {
          const Node row = m->element(r);
          row.expectArray();
          if (row.size() != 4) row.fail("expected a row of 4 numbers");
          for (size_t c = 0; c < 4; ++c) values[r * 4 + c] = row.element(c).number();
        }
      } else {
        m->fail("expected 16 numbers or 4 rows of 4 (row-major)");
      }
      if (values[12] != 0 || values[13] != 0 || values[14] != 0 || values[15] != 1)
        m->fail("the last row must be [0, 0, 0, 1]: only affine transforms are supported");
      const Transform t(values);
      if (!t.isInvertible()) m->fail("matrix is singular; expected an invertible transform");
      return t;
    }
    Transform scale, rotate, translate;
    if (auto s = o.optional("scale")) {
      Vec3f v;
      if (s->value().is_number()) v = Vec3f(float(s->number()));
      else v = s->vec3();
      if (v.x == 0 || v.y == 0 || v.z == 0) s->fail("scale must be non-zero on every axis");
      scale = Transform::scale(v);
      if (parts) parts->scale = v;
    }
    if (auto r = o.optional("rotate")) {
      const Quaternion q = detail::readRotation(*r);
      rotate = Transform::rotateQuaternion(q.w, q.x, q.y, q.z);
      if (parts) parts->rotate = q;
    }
    if (auto t = o.optional("translate")) {
      translate = Transform::translate(t->vec3());
      if (parts) parts->translate = t->vec3();
    }
    return translate * rotate * scale;
  }

  int materialFor(const Node& node) {
    const std::string name = node.string();
    auto it = materialIndex_.find(name);
    if (it == materialIndex_.end()) {
      std::vector<std::string> names;
      for (const auto& [n, idx] : materialIndex_) names.push_back(n);
      node.fail("material \"" + name + "\" is not defined" + didYouMean(name, names) +
                (names.empty() ? "; the scene defines no materials" : "; expected one of " + joinQuoted(names)));
    }
    return it->second;
  }

  // Reads a mesh file once, however many objects use it.
  const PolygonMesh& meshFile(const Node& node, const std::string& path, std::vector<std::string>& warnings) {
    auto it = meshCache_.find(path);
    if (it != meshCache_.end()) return *it->second;
    auto mesh = std::make_unique<PolygonMesh>();
    MeshValidation validation;
    try {
      *mesh = prepareMesh(readMesh(path), path, &validation);
    } catch (const InputError& e) {
      // The mesh file's own location is the useful one; say which object asked for it.
      throw InputError(e.where(), e.problem() + " (mesh of " + node.path() + " in " + file_ + ")");
    }
    if (validation.repaired()) warnings.push_back(path + ": " + validation.summary());
    if (mesh->faceCount() == 0) node.fail("mesh \"" + path + "\" has no faces left to render");
    if (mesh->normals.empty()) computeVertexNormals(*mesh);
    return *meshCache_.emplace(path, std::move(mesh)).first->second;
  }

  // A curve shape: {"type": "curve", "basis", "points", "tangents" (hermite), "radius" or "radii"},
  // stored as Bézier control points with their radii, placed in world space unless it moves.
  void readCurve(const Node& shape, Object& object) {
    ObjectReader o(shape, {"type", "basis", "points", "tangents", "radius", "radii"});
    o.finish();
    object.kind = ShapeKind::Curve;
    CubicBasis basis = CubicBasis::Bezier;
    if (auto b = o.optional("basis")) {
      const std::string name = b->choice({"bezier", "bspline", "catmull-rom", "hermite"}, "curve basis");
      basis = name == "bezier" ? CubicBasis::Bezier : name == "bspline" ? CubicBasis::BSpline
              : name == "catmull-rom"                ? CubicBasis::CatmullRom
                                                     : CubicBasis::Hermite;
    }
    const Node points = o.get("points");
    points.expectArray();
    if (o.has("radius") && o.has("radii")) shape.fail("give \"radius\" or \"radii\", not both");
    std::vector<double> radii(points.size(), 0.05);
    if (auto r = o.optional("radius")) radii.assign(points.size(), r->number(1e-30, 1e30));
    if (auto r = o.optional("radii")) {
      r->expectArray();
      if (r->size() != points.size())
        r->fail("expected one radius per point: " + std::to_string(points.size()) + " points, " + std::to_string(r->size()) + " radii");
      for (size_t i = 0; i < r->size(); ++i) radii[i] = r->element(i).number(1e-30, 1e30);
    }
    std::vector<std::array<double, 4>> controls, tangents;
    for (size_t i = 0; i < points.size(); ++i) {
      const Vec3f p = points.element(i).vec3();
      controls.push_back({p.x, p.y, p.z, radii[i]});
    }
    if (auto t = o.optional("tangents")) {
      if (basis != CubicBasis::Hermite) t->fail("\"tangents\" belong to a \"hermite\" curve");
      t->expectArray();
      for (size_t i = 0; i < t->size(); ++i) {
        const Vec3f d = t->element(i).vec3();
        tangents.push_back({d.x, d.y, d.z, 0.0});
      }
    }
    std::vector<std::array<double, 4>> bezier;
    try {
      bezier = toBezierControls<4>(basis, controls, tangents);
    } catch (const InputError& e) {
      points.fail(e.problem());
    }
    for (const auto& c : bezier)
      for (double v : c) object.curveControls.push_back(float(v));
  }

  // A patches shape: {"type": "patches", "basis", "points", "patches", "tessellation" or
  // "edge_length"}, tessellated in object space (patches.h).
  PolygonMesh readPatches(const Node& shape) {
    ObjectReader o(shape, {"type", "basis", "points", "patches", "tessellation", "edge_length"});
    o.finish();
    PatchSet set;
    if (auto b = o.optional("basis"))
      set.basis = b->choice({"bezier", "bspline"}, "patch basis") == "bezier" ? PatchBasis::Bezier : PatchBasis::BSpline;
    const Node points = o.get("points");
    points.expectArray();
    for (size_t i = 0; i < points.size(); ++i) set.points.push_back(points.element(i).vec3());
    const Node patches = o.get("patches");
    patches.expectArray();
    if (patches.size() == 0) patches.fail("expected at least one patch");
    for (size_t k = 0; k < patches.size(); ++k) {
      const Node patch = patches.element(k);
      patch.expectArray();
      if (patch.size() != 16) patch.fail("a bicubic patch has 16 control point indices, not " + std::to_string(patch.size()));
      std::array<uint32_t, 16> indices;
      for (size_t i = 0; i < 16; ++i) {
        const Node index = patch.element(i);
        indices[i] = uint32_t(index.integer(0, 1ll << 31));
        if (indices[i] >= set.points.size())
          index.fail("control point index " + std::to_string(indices[i]) + " is out of range (there are " +
                     std::to_string(set.points.size()) + " points, numbered from 0)");
      }
      set.patches.push_back(indices);
    }
    PatchTessellation tessellation;
    if (o.has("tessellation") && o.has("edge_length")) shape.fail("give \"tessellation\" or \"edge_length\", not both");
    if (auto t = o.optional("tessellation")) tessellation.rate = int(t->integer(1, kMaxPatchRate));
    else if (auto e = o.optional("edge_length")) tessellation.edgeLength = e->number(1e-30, 1e30);
    else tessellation.rate = 8;
    try {
      return tessellatePatches(set, tessellation, file_);
    } catch (const InputError& e) {
      shape.fail(e.problem());
    }
  }

  // "include": a glTF file name, an object {"file", "transform", "camera", "light_scale"}, or an
  // array of either.
  void readIncludes(const Node& node, Scene& scene, bool sceneHasCamera) {
    std::vector<Node> entries;
    if (node.value().is_array()) {
      for (size_t i = 0; i < node.size(); ++i) entries.push_back(node.element(i));
    } else {
      entries.push_back(node);
    }
    bool cameraTaken = sceneHasCamera;
    for (const Node& e : entries) {
      GltfInclude include;
      include.sceneFile = file_;
      include.where = e.path();
      Node fileNode = e;
      if (e.value().is_object()) {
        ObjectReader o(e, {"file", "transform", "camera", "light_scale"});
        o.finish();
        fileNode = o.get("file");
        if (auto t = o.optional("transform")) include.placement.matrix = readTransform(*t);
        if (auto c = o.optional("camera")) {
          if (cameraTaken)
            c->fail(sceneHasCamera ? "the scene has a \"camera\" block already; remove it to use a glTF camera"
                                   : "another include already provides the camera");
          cameraTaken = true;
          if (c->value().is_string()) include.cameraName = c->nonEmptyString();
          else include.cameraIndex = int(c->integer(0, 1 << 20));
        }
        if (auto l = o.optional("light_scale")) include.lightScale = float(l->number(0, 1e12));
      } else if (!e.value().is_string()) {
        e.fail("expected a glTF file name or an object with \"file\"");
      }
      include.path = resolve(fileNode.nonEmptyString());
      std::error_code ec;
      if (!fs::is_regular_file(include.path, ec)) fileNode.fail("glTF file \"" + include.path + "\" does not exist or is not a file");
      importGltf(include, scene);
    }
  }

  void readObjects(const Node& node, Scene& scene) {
    node.expectArray();
    std::set<std::string> names;
    for (size_t i = 0; i < node.size(); ++i) {
      const Node objNode = node.element(i);
      ObjectReader o(objNode, {"name", "material", "mesh", "shape", "points", "transform", "geometry", "animation"});
      o.finish();
      Object object;
      const Node nameNode = o.get("name");
      object.name = nameNode.nonEmptyString();
      if (!names.insert(object.name).second) nameNode.fail("object name \"" + object.name + "\" is used twice");
      detail::TransformParts parts;
      bool placedByMatrix = false;
      if (auto t = o.optional("transform")) object.worldFromObject = readTransform(*t, &parts, &placedByMatrix);
      TransformLayer placement;
      if (auto a = o.optional("animation")) {
        if (placedByMatrix)
          a->fail("an object placed by a \"matrix\" cannot be animated; give its transform as translate, rotate and scale");
        placement = detail::readObjectAnimation(*a, parts);
        object.worldFromObject = placement.at(0.0);
      } else {
        placement.matrix = object.worldFromObject;
      }
      object.placement.layers.push_back(placement);
      if (auto m = o.optional("material")) object.material = materialFor(*m);
      if (int(o.has("mesh")) + int(o.has("shape")) + int(o.has("points")) != 1)
        objNode.fail("an object needs exactly one of \"mesh\", \"shape\" or \"points\"");

      PolygonMesh shapeMesh;
      const PolygonMesh* source = nullptr;
      std::string meshPath;
      PointCloud cloud;
      if (auto m = o.optional("mesh")) {
        meshPath = resolve(m->nonEmptyString());
        source = &meshFile(*m, meshPath, scene.warnings);
      } else if (auto p = o.optional("points")) {
        meshPath = resolve(p->nonEmptyString());
        cloud = pointsFile(*p, meshPath);
      } else {
        const Node shape = o.get("shape");
        shape.expectObject();
        if (!shape.value().contains("type")) shape.fail("missing required key \"type\"");
        const Node typeNode = shape.member("type");
        const std::string type = typeNode.string();
        if (type == "sphere") {
          ObjectReader so(shape, {"type", "radius"});
          so.finish();
          object.kind = ShapeKind::Sphere;
          if (auto r = so.optional("radius")) object.radius = float(r->number(1e-30, 1e30));
        } else if (type == "plane") {
          ObjectReader so(shape, {"type", "size"});
          so.finish();
          float size = 1;
          if (auto s = so.optional("size")) size = float(s->number(1e-30, 1e30));
          shapeMesh = makePlane(size);
          source = &shapeMesh;
        } else if (type == "box") {
          ObjectReader so(shape, {"type", "size"});
          so.finish();
          Vec3f size(1.0f);
          if (auto s = so.optional("size")) {
            size = s->value().is_number() ? Vec3f(float(s->number(1e-30, 1e30))) : s->vec3();
            if (!(size.x > 0 && size.y > 0 && size.z > 0)) s->fail("box size must be positive on every axis");
          }
          shapeMesh = makeBox(size);
          source = &shapeMesh;
        } else if (type == "curve") {
          readCurve(shape, object);
        } else if (type == "patches") {
          shapeMesh = readPatches(shape);
          source = &shapeMesh;
        } else {
          const std::vector<std::string> choices{"sphere", "plane", "box", "curve", "patches"};
          typeNode.fail("unknown shape \"" + type + "\"" + didYouMean(type, choices) + "; expected one of " +
                        joinQuoted(choices));
        }
      }

      std::vector<GeometryOp> ops;
      std::vector<double> cacheContext;  // what the ops read beyond their parameters, for the cache key
      if (auto g = o.optional("geometry")) {
        g->expectArray();
        if (object.kind == ShapeKind::Sphere && g->size() > 0)
          g->fail("a sphere is exact and takes no geometry operations; use a mesh");
        if (object.kind == ShapeKind::Curve && g->size() > 0) g->fail("a curve takes no geometry operations");
        for (size_t k = 0; k < g->size(); ++k) {
          ops.push_back(detail::readGeometryOp(g->element(k)));
          if (std::holds_alternative<ReconstructOp>(ops.back()) && (k > 0 || !o.has("points")))
            g->element(k).fail("reconstruct makes a surface from \"points\": it must be the first op of an object "
                               "given by \"points\", not of one with a mesh or shape");
        }
        for (GeometryOp& op : ops)
          if (auto* d = std::get_if<DisplaceOp>(&op); d && d->options.edgePixels > 0) {
            d->options.pixelsBetween = pixelMeasure(scene, object.worldFromObject);
            if (cacheContext.empty()) cacheContext = pixelMeasureInputs(scene, object.worldFromObject);
          }
      }

      if (object.kind == ShapeKind::Curve && !object.moves()) placeCurve(object);
      if (object.kind != ShapeKind::Mesh) {
        if (object.material < 0) objNode.fail("missing required key \"material\"");
      } else {
        PolygonMesh processed;
        // A point cloud becomes a surface first: with the defaults when the list does not say how.
        if (o.has("points") && (ops.empty() || !std::holds_alternative<ReconstructOp>(ops.front())))
          ops.insert(ops.begin(), ReconstructOp{});
        if (o.has("points")) {
          processed = runPipeline(objNode, cloud, ops, cacheContext, meshPath, object.name, scene);
          source = &processed;
        } else if (!ops.empty()) {
          processed = runPipeline(objNode, *source, ops, cacheContext, meshPath.empty() ? file_ : meshPath, object.name,
                                  scene);
          source = &processed;
        }
        detail::setObjectMesh(object, *source);
        assignMaterials(objNode, *source, meshPath, object, scene);
      }
      scene.objects.push_back(std::move(object));
    }
  }

  // A still curve in world space: points by the transform, radii by its mean linear scale (a
  // non-uniform scale leaves the tube round: Embree's curves have one radius per point).
  static void placeCurve(Object& object) {
    const Transform& t = object.worldFromObject;
    const float scale = float(std::cbrt(std::fabs(t.determinant3x3())));
    for (size_t i = 0; i + 3 < object.curveControls.size(); i += 4) {
      float* c = &object.curveControls[i];
      const Vec3f p = t.applyToPoint(Vec3f(c[0], c[1], c[2]));
      c[0] = p.x, c[1] = p.y, c[2] = p.z, c[3] *= scale;
    }
  }

  // The length in pixels at the camera of the segment between two object-space points (0 behind
  // the camera): its world length over the pixel's width at the midpoint's depth.
  static std::function<float(const Vec3f&, const Vec3f&)> pixelMeasure(const Scene& scene, const Transform& worldFromObject) {
    const Camera& c = scene.camera;
    const Vec3f position = c.position, forward = normalize(c.lookAt - c.position);
    const float pixelsPerUnitAtUnitDepth =
        float(scene.render.height) / (2.0f * std::tan(c.fovY * float(M_PI) / 360.0f));
    // Closer than 1 % of the distance to look_at counts as that close: refining without bound
    // where a surface passes through the eye would only fill memory.
    const float nearest = 0.01f * length(c.lookAt - c.position);
    return [=](const Vec3f& a, const Vec3f& b) {
      const Vec3f wa = worldFromObject.applyToPoint(a), wb = worldFromObject.applyToPoint(b);
      const float depth = dot(0.5f * (wa + wb) - position, forward);
      if (!(depth > 0)) return 0.0f;
      return length(wa - wb) * pixelsPerUnitAtUnitDepth / std::max(depth, nearest);
    };
  }

  // A point cloud file (objects[i].points), read for the reconstruct op.
  PointCloud pointsFile(const Node& node, const std::string& path) {
    try {
      return readPointCloud(path);
    } catch (const InputError& e) {
      throw InputError(e.where(), e.problem() + " (points of " + node.path() + " in " + file_ + ")");
    }
  }

  // What pixelMeasure() reads, in the order it reads it.
  static std::vector<double> pixelMeasureInputs(const Scene& scene, const Transform& worldFromObject) {
    const Camera& c = scene.camera;
    std::vector<double> inputs{c.position.x, c.position.y, c.position.z, c.lookAt.x, c.lookAt.y, c.lookAt.z,
                               c.fovY,       double(scene.render.height)};
    inputs.insert(inputs.end(), worldFromObject.rowMajor().begin(), worldFromObject.rowMajor().end());
    return inputs;
  }

  // The object's geometry ops on its object-space mesh (or point cloud), stage by stage into the
  // scene's report; from the geometry cache when it holds the result (the stages then report
  // "cached").
  template <class Input>
  PolygonMesh runPipeline(const Node& objNode, const Input& mesh, const std::vector<GeometryOp>& ops,
                          const std::vector<double>& cacheContext, const std::string& source,
                          const std::string& objectName, Scene& scene) {
    std::optional<detail::GeometryCacheKey> key;
    if (!options_.geometryCache.empty()) {
      key = detail::geometryCacheKey(mesh, ops, cacheContext);
      std::string warning;
      if (std::optional<detail::CachedGeometry> hit = detail::readCachedGeometry(options_.geometryCache, *key, &warning)) {
        for (StageReport r : hit->reports) {
          r.details = "cached (" + formatSeconds(r.seconds) + " when computed)" + (r.details.empty() ? "" : "; " + r.details);
          r.seconds = 0;
          scene.geometryStages.push_back({objectName, r});
        }
        return std::move(hit->mesh);
      }
      if (!warning.empty()) scene.warnings.push_back(warning);
    }
    std::vector<StageReport> reports;
    PolygonMesh out;
    try {
      out = runGeometryPipeline(mesh, ops, source, &reports);
    } catch (const InputError& e) {
      throw InputError(e.where(), e.problem() + " (geometry of " + objNode.path() + " in " + file_ + ")");
    }
    for (const StageReport& r : reports) scene.geometryStages.push_back({objectName, r});
    if (out.faceCount() == 0) objNode.fail("the geometry operations left no faces");
    if (out.normals.empty()) computeVertexNormals(out);
    if (key && options_.writeGeometryCache) {
      std::string warning;
      detail::CachedGeometry entry{std::move(out), std::move(reports)};
      if (!detail::writeCachedGeometry(options_.geometryCache, *key, entry, &warning)) scene.warnings.push_back(warning);
      out = std::move(entry.mesh);
    }
    return out;
  }

  static std::string formatSeconds(double seconds) {
    char text[32];
    std::snprintf(text, sizeof text, "%.3f s", seconds);
    return text;
  }

  // Per-triangle scene materials: the object's own, else those the mesh file brings.
  void assignMaterials(const Node& objNode, const PolygonMesh& source, const std::string& meshPath, Object& object,
                       Scene& scene) {
    const size_t triangleCount = object.mesh.triangleCount();
    if (object.material >= 0) {
      object.mesh.triangleMaterials.assign(triangleCount, object.material);
      return;
    }
    if (source.materials.empty() || object.mesh.triangleMaterials.size() != triangleCount)
      objNode.fail("missing required key \"material\" (the mesh brings no materials of its own)");
    std::vector<int> sceneIndex(source.materials.size());
    for (size_t m = 0; m < source.materials.size(); ++m) {
      const std::string key = meshPath + "#" + std::to_string(m);
      auto it = meshMaterialIndex_.find(key);
      if (it == meshMaterialIndex_.end()) {
        Material mat;
        const MeshMaterial& mm = source.materials[m];
        mat.name = object.name + "/" + mm.name;
        mat.ka = mm.ka;
        mat.kd = mm.kd;
        mat.ks = mm.ks;
        mat.shininess = mm.shininess;
        mat.emission = mm.emission;
        it = meshMaterialIndex_.emplace(key, int(scene.materials.size())).first;
        scene.materials.push_back(mat);
      }
      sceneIndex[m] = it->second;
    }
    for (size_t t = 0; t < triangleCount; ++t) {
      const int32_t local = object.mesh.triangleMaterials[t];
      if (local < 0)
        objNode.fail("the mesh gives no material for some of its faces; add \"material\" to the object");
      object.mesh.triangleMaterials[t] = sceneIndex[size_t(local)];
    }
  }

  std::string file_;
  SceneOptions options_;
  fs::path baseDir_;
  JsonDocument doc_;
  std::map<std::string, int> materialIndex_;      // scene material name → index
  std::map<std::string, int> meshMaterialIndex_;  // "mesh path#material" → index of its scene copy
  std::map<std::string, std::unique_ptr<PolygonMesh>> meshCache_;
  std::vector<std::pair<std::string, Node>> attributeAovs_;  // AOVs naming mesh attributes, where they were written
  std::vector<std::pair<size_t, Node>> objectLights_;  // "object" lights (index in Scene::lights) and their object names
  std::vector<std::pair<int, Node>> visualizeNodes_;         // false-colour materials, where they were written
  std::set<int> explicitRange_;                               // ... of those, the ones with a "range"
};

}  // namespace

Scene loadSceneFromText(const std::string& text, const std::string& path, const SceneOptions& options) {
  return SceneLoader(text, path, options).load();
}

Scene loadScene(const std::string& path, const SceneOptions& options) {
  return loadSceneFromText(readTextFile(path), path, options);
}

RenderSettings loadRenderSettings(const std::string& path) {
  return SceneLoader(readTextFile(path), path).loadRenderSettings();
}

}  // namespace geri
