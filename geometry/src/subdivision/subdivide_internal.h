// Declarations shared by the subdivision sources and private to the geometry library.
#pragma once

#include "geri/geometry/subdivide.h"

#include <string>

namespace geri {

// The modified Butterfly scheme (interpolating, triangles only); subdivide() dispatches to it.
PolygonMesh subdivideButterfly(const PolygonMesh& mesh, const SubdivideOptions& options, const std::string& source);

}  // namespace geri
