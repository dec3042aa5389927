// The message of the InputError readMesh throws for a file, or a marker saying what happened
// instead (another exception, or none), for tests of bad mesh files.
#pragma once

#include "geri/core/error.h"
#include "geri/geometry/mesh_io.h"

#include <exception>
#include <string>

namespace geri::test {

inline std::string readMeshError(const std::string& path) {
  try {
    geri::readMesh(path);
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("<not an InputError: ") + e.what() + ">";
  }
  return "<no error>";
}

}  // namespace geri::test
