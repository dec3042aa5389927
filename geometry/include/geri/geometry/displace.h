// Displacement mapping: vertices moved along their smooth normals by a height texture, with
// edges split first until the displaced surface is fine enough.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/op_options.h"

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace geri {

// A scalar image sampled bilinearly at texture coordinates (u, v) in the renderer's convention
// (rows run down the image, so v = 1 is its first row), repeating outside 0..1.
struct HeightField {
  int width = 0, height = 0;
  std::vector<float> values;  // row-major, row 0 at the top
  float at(float u, float v) const;
};

struct DisplaceOptions {
  std::shared_ptr<const HeightField> texture;
  std::string texturePath;  // for messages and reports
  float scale = 1.0f;       // scene units per unit of texture value
  float offset = 0.0f;      // added to the scaled value
  // Split every edge whose displaced length exceeds this (object units) before displacing; 0:
  // displace the vertices as they are.
  float edgeLength = 0.0f;
  // Or: split every edge longer than this many pixels at the camera, as `edgePixels` of two
  // displaced object-space points measures it (the scene loader binds it to the object's
  // transform and the camera; it is 0 for points behind the camera).
  float edgePixels = 0.0f;
  std::function<float(const Vec3f&, const Vec3f&)> pixelsBetween;
  size_t maxFaces = 20'000'000;  // refinement stops before the mesh would pass this
};

// The options' one declaration (op_options.h); displace() accepts exactly these ranges (0 for
// edge_length and edge_pixels: not given). The texture is keyed by its values, not its path;
// pixelsBetween by what it measures (the scene's camera, in the cache key's context).
template <class Options, class Visit>
std::enable_if_t<std::is_same_v<std::remove_const_t<Options>, DisplaceOptions>> forEachOption(Options& o, Visit&& visit) {
  static const OpOption texture =
      OpOption("texture", "the height map, relative to the scene file").typeText("image file").mandatory();
  static const OpOption scale = OpOption("scale", "object units per unit of texture value").between(-1e6, 1e6);
  static const OpOption offset = OpOption("offset", "added to the scaled height").between(-1e6, 1e6);
  static const OpOption edgeLength =
      OpOption("edge_length", "refine until no displaced edge is longer (object units)")
          .above(0)
          .unsetMeans("none")
          .outOfRange("expected a length > 0 (object units), or leave it out for no refinement");
  static const OpOption edgePixels =
      OpOption("edge_pixels",
               "instead: refine until no displaced edge spans more pixels at the scene's camera (its world length "
               "over a pixel's width at the edge's depth, from the image height that is rendered (`render.height`, "
               "or `--resolution`) and `fov_y`; nothing behind the camera is refined, and nothing nearer than 1 % "
               "of the distance to `look_at` counts as nearer), so near surfaces get fine triangles and far ones "
               "coarse")
          .above(0)
          .unsetMeans("none")
          .outOfRange("expected a number of pixels > 0");
  static const OpOption maxFaces = OpOption("max_faces", "refinement stops before the mesh would pass this").notAKey();
  visit(texture, o.texture);
  visit(scale, o.scale);
  visit(offset, o.offset);
  visit(edgeLength, o.edgeLength);
  visit(edgePixels, o.edgePixels);
  visit(maxFaces, o.maxFaces);
}

// Triangulates `mesh`, refines it (longest edges first, each split shared by both its faces, so
// no T-junctions arise) until no displaced edge is longer than edgeLength (or edgePixels), and moves each vertex
// by (scale·h(uv) + offset) along its angle-weighted normal. A vertex takes one height however
// many UVs its corners have (seams), so shared vertices stay shared and a closed mesh stays
// closed. The result has per-corner UVs and no normals (they are recomputed from the displaced
// surface downstream). Throws InputError naming `source` for a mesh without UVs, or for
// edgePixels without a camera to measure them.
PolygonMesh displace(const PolygonMesh& mesh, const DisplaceOptions& options, const std::string& source);

}  // namespace geri
