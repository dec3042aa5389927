#include "gltf_import.h"

#include "geri/core/error.h"

namespace geri::detail {

// Being written (issue 8): until then an include is refused with a message, never half-read.
void importGltf(const GltfInclude& include, Scene&) {
  throw InputError({include.sceneFile, 0, 0, include.where}, "glTF includes are not supported by this build yet");
}

}  // namespace geri::detail
