// What `geri --version` prints: geri's version and those of the libraries it renders with.
#pragma once

#include <string>

namespace geri::cli {

std::string versionText();

}  // namespace geri::cli
