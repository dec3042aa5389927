// Isotropic remeshing of triangle meshes (Botsch & Kobbelt 2004, "A Remeshing Approach to
// Multiresolution Modeling"): split long edges, collapse short ones, flip toward valence 6 and
// away from small angles, tangential relaxation, projection back onto the input surface; creases
// and boundaries kept.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/op_options.h"

#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>

namespace geri {

struct RemeshOptions {
  // The target: at most one of these is set (the other left at NaN / 0); with neither, the
  // input's mean edge length.
  double edgeLength = NAN;
  size_t targetFaces = 0;
  int iterations = 10;
  bool keepFeatures = true;
  double featureAngle = 45;  // degrees between the two face normals of an edge
};

// The options' one declaration (op_options.h); remesh() accepts exactly these ranges.
template <class Options, class Visit>
std::enable_if_t<std::is_same_v<std::remove_const_t<Options>, RemeshOptions>> forEachOption(Options& o, Visit&& visit) {
  static const OpOption edgeLength =
      OpOption("edge_length", "the target edge length, in object units").above(0).unsetMeans("the input's mean");
  static const OpOption targetFaces =
      OpOption("target_faces",
               "about this many faces: the target edge length is that of equilateral triangles covering the "
               "input's area (area per face √3/4·L²)")
          .atLeast(1)
          .unsetMeans("—");
  static const OpOption iterations =
      OpOption("iterations", "rounds of split, collapse, flip, relaxation and projection").between(1, 100);
  static const OpOption keepFeatures =
      OpOption("keep_features",
               "keep creases (edges sharper than feature_angle): split along them only, never collapsed across or "
               "flipped, their corners fixed; boundaries are always kept");
  static const OpOption featureAngle =
      OpOption("feature_angle", "edges whose two faces' normals differ by more than this are creases")
          .between(0, 180)
          .open(true, true)
          .typeText("degrees 0 to 180");
  visit(edgeLength, o.edgeLength);
  visit(targetFaces, o.targetFaces);
  visit(iterations, o.iterations);
  visit(keepFeatures, o.keepFeatures);
  visit(featureAngle, o.featureAngle);
}

struct RemeshStats {
  size_t facesIn = 0, facesOut = 0;
  double targetLength = 0;  // the edge length aimed at
  size_t splits = 0, collapses = 0, flips = 0;
  size_t featureEdgesIn = 0;  // creases and boundary edges of the input
};

// Remeshes a triangle mesh (polygons are fan-triangulated) toward edges of one length. The
// result is manifold with the input's genus and boundary loops; normals, UVs, colours and
// materials are dropped (normals are recomputed downstream). Throws InputError naming `source`
// for a mesh that is not manifold or not orientable, for an option outside its declared range,
// for both targets given, or for a target that would make more than 2^25 faces.
// Deterministic: the result does not depend on the thread count.
PolygonMesh remesh(const PolygonMesh& mesh, const RemeshOptions& options, const std::string& source,
                   RemeshStats* stats = nullptr);

}  // namespace geri
