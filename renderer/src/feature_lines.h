// Private to the renderer: feature lines, extracted on each object's mesh for the frame's
// viewpoint (object space), or for each of several moments of its shutter under motion blur,
// projected with the camera and drawn over the image with their width, hidden where a surface
// lies in front (docs/scene-format.md, "Feature lines").
#pragma once

#include "embree_scene.h"
#include "geri/core/image.h"
#include "geri/geometry/mesh.h"
#include "geri/scene/frame.h"
#include "geri/scene/scene.h"

#include <vector>

namespace geri::detail {

// In the order of precedence where lines of equal coverage meet in a pixel (the later wins).
enum class FeatureLineKind { Valley, Ridge, Suggestive, Crease, Boundary, Silhouette };

struct FeatureLineSegment {
  Vec3f a, b;  // in the mesh's space
  FeatureLineKind kind;
};

// The segments of the kinds `lines` enables on `mesh` seen from `viewpoint` (both in the mesh's
// space), each face or edge in mesh order (deterministic):
// - silhouettes: zero crossings of g = n·(viewpoint − p) inside each triangle, n the corner
//   normals interpolated; and, along an edge where the normals are split (a sharp edge), the part
//   where g on one side and g on the other differ in sign;
// - boundaries: edges with one triangle; creases: edges whose triangles' normals differ by more than
//   creaseAngle (vertices are welded by position, so split normals or UVs make no boundary);
// - suggestive contours (DeCarlo, Finkelstein, Rusinkiewicz & Santella 2003): zeros of the radial
//   curvature κ_r = k1·cos²φ + k2·sin²φ (φ between w, the view vector projected on the tangent
//   plane, and dir1) on front-facing triangles, where D_w κ_r (w unit) is positive and, times the
//   bounding-box diagonal squared, above the threshold;
// - ridges and valleys (Ohtake, Belyaev & Seidel 2004): zeros of the extremality e = ∇k·t of the
//   principal curvature k of larger magnitude along its direction t, where it is a maximum
//   (ridge: k = k1 > |k2|, ∇e·t < 0) or minimum (valley: k = k2 < −|k1|, ∇e·t > 0) and |k| times
//   the diagonal is above the threshold.
// Suggestive contours, ridges and valleys need the mesh's k1, k2, dir1, dir2 attributes (none
// without them).
std::vector<FeatureLineSegment> extractFeatureLines(const TriangleMesh& mesh, const FeatureLines& lines,
                                                    const Vec3f& viewpoint);

// Draws every mesh object's lines into the RGBA channels of `image` (the frame's pixels, or its
// crop window's): a pixel within a line's half width of a segment is covered by (half width + ½ −
// distance) clamped to [0, 1], when the segment's point nearest to it is not hidden (a ray from
// the camera to it meets nothing more than a thousandth of its distance before it). Each pixel
// keeps its largest coverage (ties: the kind's precedence, then the earlier object), so the result
// does not depend on the order of work or the thread count.
// Without motion blur, or when nothing moves, the lines are those of the frame's camera and
// placements (`state`, the shutter's opening). Under motion blur (the shutter from
// shutterOpenSeconds, shutterSeconds long) they are extracted and drawn at N moments spread evenly
// over the shutter, each against the scene as Embree places it then (the ray time of the camera
// samples), and each pixel is the mean of the N blends: a moving line leaves a streak as long as
// the blur of its surface. N keeps the fastest bounding-box corner within half a pixel between
// moments (at most 256). What is the same at every moment is done once: the lines of still
// objects under a still camera are extracted once, and drawn once outside the film regions the
// moving objects sweep.
void drawFeatureLines(const Scene& scene, const FrameState& state, double shutterOpenSeconds, double shutterSeconds,
                      const EmbreeScene& embree, Image& image);

}  // namespace geri::detail
