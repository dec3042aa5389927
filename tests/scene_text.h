// Scenes written in a test as JSON text: loaded as if from a file in a folder that need not
// exist (relative paths resolve there), or the message their load fails with.
#pragma once

#include "geri/core/error.h"
#include "geri/scene/load_scene.h"

#include <string>

namespace geri::test {

inline const char* kSceneTextPath = "/tmp/geri-test-scenes/scene.json";

inline Scene loadText(const std::string& text) { return loadSceneFromText(text, kSceneTextPath); }

// The message loading `text` as the scene file `path` fails with.
inline std::string loadTextErrorAt(const std::string& text, const std::string& path) {
  try {
    loadSceneFromText(text, path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

inline std::string loadTextError(const std::string& text) { return loadTextErrorAt(text, kSceneTextPath); }

}  // namespace geri::test
