// Point clouds, the input of the reconstruct op: positions with optional normals, read from the
// vertices of a PLY or OBJ file by the same readers that read meshes.
#pragma once

#include "geri/core/vec.h"

#include <cstddef>
#include <string>
#include <vector>

namespace geri {

struct PointCloud {
  std::vector<Vec3f> positions;
  std::vector<Vec3f> normals;  // empty, or one unit vector per point

  size_t size() const { return positions.size(); }
};

// Reads the point cloud at `path` by its extension (case-insensitive): PLY (ASCII or binary; the
// vertex element's x, y, z and, when all three are there, nx, ny, nz) or OBJ ('v' lines, and
// 'vn' lines when there is one per 'v'). Faces, if the file has any, are not read. Throws
// InputError naming the file (and the line or element where known) when it cannot be read, is
// malformed, holds a NaN or infinite coordinate, has no points, or has normals that are not one
// per point or of zero length. Normals are returned normalised.
PointCloud readPointCloud(const std::string& path);

}  // namespace geri
