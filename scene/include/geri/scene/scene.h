// A loaded scene: everything the renderer needs, in world space, already through the
// geometry stage. Produced by loadScene() (load_scene.h); the format is docs/scene-format.md.
#pragma once

#include "geri/core/colormap.h"
#include "geri/core/pixel_type.h"  // ExrPixelType (render.pixel_type)
#include "geri/core/texture.h"     // Texture, TextureWrap (Scene::textures)
#include "geri/core/transform.h"
#include "geri/core/vec.h"
#include "geri/geometry/mesh.h"
#include "geri/geometry/pipeline.h"
#include "geri/scene/motion.h"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace geri {

// How the per-pixel samples are spread: each pixel's samples are drawn from the filter's
// own distribution around the pixel centre (filter importance sampling), so every sample
// has weight one and pixels never share samples.
enum class PixelFilter { Box, Tent, Gaussian };

// The frames a render covers: start, start + step, … up to end (inclusive), frame k at time
// k / fps seconds; or, when `list` is not empty, the frames it holds (ascending, each once; a
// command line's frame list), from start = its first to end = its last.
struct FrameRange {
  int start = 0, end = 0, step = 1;
  std::vector<int> list;
  int count() const { return !list.empty() ? int(list.size()) : end < start ? 0 : (end - start) / step + 1; }
};

// Feature lines drawn over the image (renderer/src/feature_lines.*, docs/scene-format.md "Feature
// lines"): each kind is off unless given, with its colour and width in pixels.
struct FeatureLineStyle {
  bool enabled = false;
  Vec3f color{0.0f};
  float width = 1.0f;
};
struct FeatureLines {
  FeatureLineStyle silhouette, boundary, crease, suggestive, ridge, valley;
  float creaseAngle = 30.0f;  // degrees between the two faces' normals
  // Suggestive contours: D_w κ_r·d² above this (d the object's bounding-box diagonal, w the unit
  // projected view direction); ridges and valleys: |κ|·d above this.
  float suggestiveThreshold = 0.0f, ridgeThreshold = 0.0f, valleyThreshold = 0.0f;
  bool any() const {
    return silhouette.enabled || boundary.enabled || crease.enabled || suggestive.enabled || ridge.enabled ||
           valley.enabled;
  }
  bool needsCurvature() const { return suggestive.enabled || ridge.enabled || valley.enabled; }
};

struct RenderSettings {
  int width = 640;
  int height = 360;
  int spp = 16;
  int maxDepth = 5;  // secondary-ray generations: 0 shades camera hits only
  int lightSamples = 16;  // per area light and shading point, stratified
  uint64_t seed = 0;
  // Absolute or relative to the working directory (resolved by the loader). A "####" run (as
  // many digits as #s) or a printf-style %d / %0Nd in the file name stands for the frame number.
  std::string output;
  std::string preview;       // PNG path, empty for none; takes a frame pattern as output does
  // Built-in AOVs (core/builtin_aovs.h: Z, N, albedo, objectId, cryptomatte_object,
  // cryptomatte_material) and names of per-vertex mesh attributes (see aovChannels() in
  // renderer/render.h).
  std::vector<std::string> aovs;
  int cryptomatteLevels = 6;  // ranked (id, coverage) pairs per pixel of each Cryptomatte AOV
  PixelFilter filter = PixelFilter::Box;
  ExrPixelType pixelType = ExrPixelType::Half;
  // The ray-tracing acceleration structure's layout: Fast (Embree's default: triangles' vertices
  // copied into the leaves, the fastest to trace), Compact (leaves hold indices: about half the
  // memory, built faster, traced about 20% slower), or Auto: Compact from kCompactBvhTriangles
  // triangles in the scene, where memory and the build outweigh the tracing.
  enum class BvhLayout { Auto, Fast, Compact } bvh = BvhLayout::Auto;
  static constexpr size_t kCompactBvhTriangles = 8'000'000;
  FrameRange frames;
  FeatureLines lines;  // render.lines: the default of every mesh object without its own "lines"
  double fps = 24;
  // Motion blur: the shutter is open over [frame + shutterOpen, frame + shutterClose] in frame
  // units; each camera sample gets its own time in there. Equal: no blur.
  float shutterOpen = 0, shutterClose = 0;
  bool motionBlur() const { return shutterClose > shutterOpen; }
  // The part of the image rendered, as fractions of its width and height from the top left
  // (pbrt-v4's crop window); the pixels are those from ceil(width·x0) to ceil(width·x1) − 1, and
  // likewise in y, so crops that share an edge share no pixel and leave none out.
  struct CropWindow {
    double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
    bool whole() const { return x0 == 0 && x1 == 1 && y0 == 0 && y1 == 1; }
  } crop;
  // The crop's pixels: [pixelX0, pixelX1) × [pixelY0, pixelY1).
  int pixelX0() const { return int(std::ceil(width * crop.x0)); }
  int pixelX1() const { return int(std::ceil(width * crop.x1)); }
  int pixelY0() const { return int(std::ceil(height * crop.y0)); }
  int pixelY1() const { return int(std::ceil(height * crop.y1)); }
};

struct Camera {
  Vec3f position{0, 0, 5};
  Vec3f lookAt{0, 0, 0};
  Vec3f up{0, 1, 0};
  float fovY = 45.0f;  // vertical field of view, degrees
  // Thin lens: radius of the aperture in scene units (0: a pinhole, everything sharp) and the
  // distance along the viewing direction of the plane in focus (0: that of look_at).
  float apertureRadius = 0.0f;
  float focusDistance = 0.0f;
};

// A false-colour material: kd (and ka) at each point come from a colour map of a per-vertex
// attribute, interpolated across the triangle, mapped linearly from [low, high] to [0, 1].
struct Visualization {
  std::string attribute;  // empty: an ordinary material
  Colormap colormap = Colormap::Diverging;
  float low = 0, high = 1;
  std::string legend;  // a colour-bar image to write beside the render (resolved path), or empty
};

// The shading model of a material: Phong's (the default), cel bands (toon) or Gooch, Gooch,
// Shirley & Cohen's (1998) cool-to-warm tones; renderer/src/<model>_shading.cpp.
enum class ShadingKind { Phong, Toon, Gooch };

struct Material {
  std::string name;
  // Indices into Scene::textures, or −1. kd_texture scales kd and ka (which then default to 1),
  // ks_texture ks, emission_texture emission, per channel, at the hit's UV (through the
  // texture's Texture::uvTransform).
  int kdTexture = -1, ksTexture = -1, emissionTexture = -1;
  // Data textures that bend the shading normal: a tangent-space normal map (RGB = (n + 1)/2 in
  // the frame dp/du, dp/dv, n), and a height field whose slope, times bumpScale scene units per
  // unit of texture value, tilts the normal as a displacement along it would (Blinn 1978).
  int normalTexture = -1, bumpTexture = -1;
  float bumpScale = 1.0f;
  Vec3f ka{0.8f};  // ambient reflectance; defaults to kd
  Vec3f kd{0.8f};
  Vec3f ks{0.0f};
  float shininess = 32.0f;
  Vec3f emission{0.0f};
  // Whitted (1980) secondary rays, added to the Phong terms above: a mirror reflection weighted by
  // `reflectivity`, and for `transparency` > 0 a dielectric with index `ior` inside (relative to
  // the outside, where the triangles face), which splits that weight into reflection and Snell
  // refraction by Schlick's Fresnel factor (all reflection past the critical angle). `opacity` < 1
  // lets that share of the light pass through unchanged, as a cut-out or veil.
  Vec3f reflectivity{0.0f};
  Vec3f transparency{0.0f};
  float ior = 1.5f;
  float opacity = 1.0f;
  Visualization visualize;
  ShadingKind shading = ShadingKind::Phong;
  // Toon: K_D·band(N·L)·I_L, N·L ∈ [0, 1] cut into `toonBands` equal steps (band i of n is
  // i/(n − 1)); or, when toonRamp is not empty, K_D times the ramp's colour at u = max(N·L, 0),
  // interpolated linearly between its samples (centred in equal cells, as a 1-D image's pixels).
  int toonBands = 3;
  std::vector<Vec3f> toonRamp;
  // Gooch: k_cool = cool + α·K_D, k_warm = warm + β·K_D (Gooch et al. 1998, §4.2).
  Vec3f goochCool{0.0f, 0.0f, 0.55f}, goochWarm{0.3f, 0.3f, 0.0f};
  float goochAlpha = 0.25f, goochBeta = 0.5f;
  bool textured() const {
    return kdTexture >= 0 || ksTexture >= 0 || emissionTexture >= 0 || normalTexture >= 0 || bumpTexture >= 0;
  }
  bool secondaryRays() const {
    return reflectivity.x > 0 || reflectivity.y > 0 || reflectivity.z > 0 || transmits();
  }
  // Whether shadow rays pass it (attenuated) rather than stop.
  bool transmits() const { return transparency.x > 0 || transparency.y > 0 || transparency.z > 0 || opacity < 1; }
};

enum class LightType { Point, Directional, Spot, Quad, Sphere, Object };

// Point, directional and spot lights deliver `intensity` (at unit distance, with inverse-square
// falloff, for point and spot). Area lights (quad, sphere) emit radiance `intensity` from their
// surface and are sampled `render.lightSamples` times per shading point for soft shadows; camera
// and secondary rays that meet one (a quad from its emitting side, a sphere from outside) before
// any surface see its radiance, but they block no light and cast no shadow.
struct Light {
  LightType type = LightType::Point;
  Vec3f position{0.0f};       // point, spot; the centre of a sphere light
  Vec3f direction{0, -1, 0};  // unit, the direction light travels (directional, spot)
  Vec3f intensity{1.0f};
  // Quad: the parallelogram corner + s·edge1 + t·edge2, s, t ∈ [0, 1], emitting to the side
  // edge1 × edge2 points to. Sphere: radius.
  Vec3f corner{0.0f}, edge1{1, 0, 0}, edge2{0, 0, 1};
  float radius = 1.0f;
  // Object: an emissive mesh or sphere of the scene lights the others with its materials'
  // emission as radiance (the object's index in Scene::objects).
  int object = -1;
  bool isArea() const { return type == LightType::Quad || type == LightType::Sphere || type == LightType::Object; }
  float innerAngle = 30.0f;  // spot: full intensity within this half-angle (degrees)
  float outerAngle = 45.0f;  // spot: zero outside this half-angle (degrees)
};

enum class ShapeKind { Mesh, Sphere, Curve };

struct Object {
  std::string name;
  ShapeKind kind = ShapeKind::Mesh;
  // Mesh: triangles in world space, or in object space for an object that moves
  // (placement.animated()); triangleMaterials holds scene material indices (never -1).
  TriangleMesh mesh;
  int material = -1;  // the object's material (scene index); for meshes also in triangleMaterials
  // Sphere: exact, radius `radius` about the object-space origin, under worldFromObject.
  float radius = 1.0f;
  // Curve: a round tube along a piecewise cubic, as Bézier control points (x, y, z, radius), four
  // floats each, 3n + 1 of them; in world space for a still object, object space for a moving one.
  std::vector<float> curveControls;
  // The placement at time 0 (the loader bakes it into a still mesh), and over time.
  Transform worldFromObject;
  Placement placement;
  FeatureLines lines;  // its "lines", or render.lines (meshes only)
  bool moves() const { return placement.animated(); }
};

struct Scene {
  std::string file;  // the scene file it came from
  RenderSettings render;
  Camera camera;
  Vec3f ambient{0.0f};
  Vec3f background{0.0f};
  std::vector<Material> materials;
  std::vector<Texture> textures;  // each (path, colour, wrap, UV transform) once
  std::vector<Light> lights;
  std::vector<Object> objects;
  // What moves besides objects: the camera's keys, and per light and per material (indexed as
  // lights and materials, or empty when nothing of that kind is animated).
  CameraMotion cameraMotion;
  std::vector<LightMotion> lightMotions;
  std::vector<MaterialMotion> materialMotions;
  bool animated() const;
  std::vector<std::string> warnings;  // repairs made on load (e.g. degenerate faces dropped)
  // What the scene was read from, for sceneInputsHash() (load_scene.h): the scene text's XXH3
  // and the files it names, in reading order (includes, meshes, point clouds, displacement
  // textures; material textures are `textures`).
  uint64_t sceneTextHash = 0;
  std::vector<std::string> sourceFiles;
  struct GeometryStage {
    std::string object;
    StageReport report;
  };
  std::vector<GeometryStage> geometryStages;  // each object's pipeline, stage by stage
};

}  // namespace geri
