// Private to imageio and its OpenImageIO module: the one way their files are written, whole or
// not at all.
#pragma once

#include <functional>
#include <string>

namespace geri::detail {

// This machine's name up to its first dot, as it goes into temporary names.
std::string shortHostName();

// The hidden temporary beside `path` that keeps its extension (writers pick the format by it):
// ".<stem>.tmp<pid>@<host><ext>" (imageTemporaries() in image_io.h finds them). The host tells
// which machine may judge whether the writer still runs, when several write into one folder.
std::string temporaryBeside(const std::string& path);

// Makes `path`'s missing parent folders, has `write` write the whole file at the temporary it is
// given (returning "" when done, else why not), and renames the temporary into place: a file
// under the final name is always complete. On failure the temporary is removed and RuntimeError
// names `path` and the reason.
void writeAtomically(const std::string& path, const std::function<std::string(const std::string& temporary)>& write);

}  // namespace geri::detail
