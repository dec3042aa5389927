// Private to the scene module: the geometry stage's results kept on disk, so that loading the
// same object again (another frame range on another node, the next render) skips its ops.
//
// An entry is keyed by a 128-bit XXH3 hash of everything the ops' output depends on: the mesh
// as the pipeline receives it (every position, face and attribute, so a changed file, an edited
// MTL or a changed built-in shape all miss), each op with every option its declaration lists
// (forEachOption; a displacement texture by its pixel values), what the op reads from the scene
// beyond that (PixelMeasure's fields, for a displacement refined by pixels), and kFormatVersion. The file holds the output mesh with
// all its attributes and the stage reports, behind a header and a checksum; a file that fails
// any check is ignored with a warning and replaced, never trusted. Writers write a temporary in
// the cache folder and rename it into place, so concurrent writers (tasks on several nodes over
// one shared file system) leave one whole file.
#pragma once

#include "geri/geometry/mesh.h"
#include "geri/geometry/pipeline.h"
#include "geri/geometry/point_cloud.h"

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace geri::detail {

struct GeometryCacheKey {
  std::array<uint8_t, 16> bytes{};
  std::string hex() const;  // 32 hex digits, the entry's file name
  bool operator==(const GeometryCacheKey& other) const { return bytes == other.bytes; }
};

// The key of `ops` run on `input`. `context` holds whatever else the ops read: the camera and
// placement a displacement's edge_pixels are measured with (PixelMeasure::cacheContext()), or
// nothing.
GeometryCacheKey geometryCacheKey(const PolygonMesh& input, const std::vector<GeometryOp>& ops,
                                  const std::vector<double>& context);
// The same for a point cloud, the input of a list that starts with reconstruct.
GeometryCacheKey geometryCacheKey(const PointCloud& input, const std::vector<GeometryOp>& ops,
                                  const std::vector<double>& context);

struct CachedGeometry {
  PolygonMesh mesh;
  std::vector<StageReport> reports;  // as the ops reported them when they ran
};

// The entry's bytes: header (magic, format version, key, payload size, XXH3-128 checksum of
// the payload), then the payload. Little-endian as written; a file from a machine of the other
// byte order fails the magic check.
std::string encodeCachedGeometry(const GeometryCacheKey& key, const CachedGeometry& entry);
// The entry bytes for a payload given as bytes: the header for `payload`, then `payload` (what
// encodeCachedGeometry does with the payload it makes; fuzzing feeds its own through it).
std::string geometryCacheEntry(const GeometryCacheKey& key, const std::string& payload);
// Throws std::runtime_error saying what is wrong for bytes that are not a whole, intact entry
// for `key`, or whose mesh is inconsistent (an index out of range, counts that disagree).
CachedGeometry decodeCachedGeometry(const std::string& bytes, const GeometryCacheKey& key);

// The path of `key`'s entry in `folder`.
std::string geometryCachePath(const std::string& folder, const GeometryCacheKey& key);

// The entry for `key` in `folder`, or nothing when there is none. A file that is there but
// unreadable, truncated, corrupt or foreign gives nothing and a warning in `warning`.
std::optional<CachedGeometry> readCachedGeometry(const std::string& folder, const GeometryCacheKey& key,
                                                 std::string* warning);

// Stores the entry (creating `folder`): a temporary beside the entry, renamed over it. A failure
// (a read-only folder, a full disk) leaves no file and says why in `warning`; the render goes on.
bool writeCachedGeometry(const std::string& folder, const GeometryCacheKey& key, const CachedGeometry& entry,
                         std::string* warning);

}  // namespace geri::detail
