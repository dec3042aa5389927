#include "geri/geometry/mesh_io.h"
#include "geri/geometry/point_cloud.h"

#include "geri/geometry/mesh_ops.h"
#include "readers.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <system_error>

#ifdef __unix__
#include <fcntl.h>
#include <sys/mman.h>  // madvise
#include <sys/stat.h>
#include <unistd.h>
#endif

namespace geri {

namespace meshio {

// The file is read into memory rather than mapped: a mapped file that another process
// truncates while it is parsed turns the next access past the new end into SIGBUS, which no
// bounds check can prevent. One read() into a buffer advised for huge pages is no slower than
// the mapping was (a 97 MB binary PLY from the page cache: 0.08 s either way, tests/fuzz/README.md).
FileBytes::FileBytes(const std::string& path) {
#ifdef __unix__
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path, 0, "", std::string("cannot open the file: ") + std::strerror(errno));
  struct stat status;
  size_t capacity = 1 << 16;
  if (::fstat(fd, &status) == 0 && S_ISREG(status.st_mode) && status.st_size > 0) capacity = size_t(status.st_size);
  const auto allocate = [&](size_t bytes) {
    std::unique_ptr<char[]> block(new char[bytes]);  // not zeroed: every byte kept is read into
    adviseHugePages(block.get(), bytes);
    return block;
  };
  storage_ = allocate(capacity);
  for (;;) {
    if (size_ == capacity) {
      // As large as fstat said; the file may have grown since, so look for more.
      char next;
      const ssize_t got = ::read(fd, &next, 1);
      if (got == 0) break;
      if (got < 0 && errno == EINTR) continue;
      if (got < 0) break;  // reported below
      std::unique_ptr<char[]> larger = allocate(capacity * 2);
      std::memcpy(larger.get(), storage_.get(), size_);
      storage_ = std::move(larger);
      capacity *= 2;
      storage_[size_++] = next;
      continue;
    }
    const ssize_t got = ::read(fd, storage_.get() + size_, capacity - size_);
    if (got == 0) break;  // the end, or the file was truncated while read: what was read is parsed
    if (got < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      fail(path, 0, "", std::string("error while reading the file: ") + std::strerror(error));
    }
    size_ += size_t(got);
  }
  ::close(fd);
  data_ = storage_.get();
#else
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> file(std::fopen(path.c_str(), "rb"), &std::fclose);
  if (!file) fail(path, 0, "", std::string("cannot open the file: ") + std::strerror(errno));
  std::string buffer;
  char chunk[1 << 16];
  size_t got;
  while ((got = std::fread(chunk, 1, sizeof chunk, file.get())) > 0) buffer.append(chunk, got);
  if (std::ferror(file.get())) fail(path, 0, "", std::string("error while reading the file: ") + std::strerror(errno));
  storage_.reset(new char[buffer.size() + 1]);
  std::memcpy(storage_.get(), buffer.data(), buffer.size());
  data_ = storage_.get();
  size_ = buffer.size();
#endif
}

void adviseHugePages(const void* data, size_t bytes) {
#ifdef __linux__
  // Only whole 2 MiB pages inside the array, and only for arrays where it pays.
  constexpr uintptr_t kHugePage = uintptr_t(2) << 20;
  if (bytes < 2 * kHugePage) return;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHugePage - 1) & ~(kHugePage - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHugePage - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);  // a hint: failure is fine
#else
  (void)data;
  (void)bytes;
#endif
}

bool parseDouble(const char* begin, const char* end, double& out) {
  if (begin < end && *begin == '+') ++begin;
  if (begin == end) return false;
  const auto result = std::from_chars(begin, end, out);
  // from_chars leaves `out` untouched when the magnitude is out of range; strtod tells
  // overflow (an infinity, which the finiteness checks then report with the element named)
  // from underflow (a harmless zero or denormal).
  if (result.ec == std::errc::result_out_of_range && result.ptr == end) {
    out = std::strtod(std::string(begin, end).c_str(), nullptr);
    return true;
  }
  return result.ec == std::errc() && result.ptr == end;
}

bool parseInteger(const char* begin, const char* end, long long& out) {
  if (begin < end && *begin == '+') ++begin;
  if (begin == end) return false;
  const auto result = std::from_chars(begin, end, out);
  return result.ec == std::errc() && result.ptr == end;
}

}  // namespace meshio

namespace {

std::string lowercaseExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext)
    if (c >= 'A' && c <= 'Z') c = char(c - 'A' + 'a');
  return ext;
}

// Checked here, once, so every format reports a missing or unreadable file the same way
// (tinyobjloader and tinygltf would each phrase it differently, or not at all). `kind` is
// "mesh" or "point cloud", `formats` what such a file may be.
void requireReadableFile(const std::string& path, const std::string& kind, const std::string& formats) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  // ELOOP (a symlink loop), EACCES on a parent directory and the like are not "does not exist".
  if (ec && ec != std::errc::no_such_file_or_directory && ec != std::errc::not_a_directory)
    meshio::fail(path, 0, "", "cannot access the " + kind + " file: " + ec.message() + "; expected a readable " + kind + " file");
  if (ec || !std::filesystem::exists(status))
    meshio::fail(path, 0, "", kind + " file does not exist; expected a path to an existing " + formats + " file");
  if (std::filesystem::is_directory(status))
    meshio::fail(path, 0, "", "is a directory; expected a " + kind + " file");
  // Opening a FIFO or device would block or never end.
  if (!std::filesystem::is_regular_file(status))
    meshio::fail(path, 0, "", "is not a regular file; expected a " + kind + " file");
  std::FILE* probe = std::fopen(path.c_str(), "rb");
  if (!probe) meshio::fail(path, 0, "", "cannot open the " + kind + " file: " + std::strerror(errno));
  std::fclose(probe);
}

}  // namespace

PolygonMesh readMesh(const std::string& path, MeshReadWarnings* warnings) {
  const std::string ext = lowercaseExtension(path);
  PolygonMesh (*reader)(const std::string&, MeshReadWarnings&) = nullptr;
  if (ext == ".obj") reader = &meshio::readObj;
  else if (ext == ".ply") reader = &meshio::readPly;
  else if (ext == ".off") reader = &meshio::readOff;
  else if (ext == ".stl") reader = &meshio::readStl;
  else if (ext == ".gltf") reader = [](const std::string& p, MeshReadWarnings& w) { return meshio::readGltf(p, false, w); };
  else if (ext == ".glb") reader = [](const std::string& p, MeshReadWarnings& w) { return meshio::readGltf(p, true, w); };
  else
    meshio::fail(path, 0, "",
                 (ext.empty() ? std::string("mesh file has no extension") : "unsupported mesh file extension '" + ext + "'") +
                     "; expected one of .obj, .ply, .off, .stl, .gltf, .glb (case-insensitive)");
  requireReadableFile(path, "mesh", "OBJ, PLY, OFF, STL or glTF");
  MeshReadWarnings dropped;
  PolygonMesh mesh = reader(path, warnings ? *warnings : dropped);
  checkMeshIndices(mesh, path);
  // Nothing downstream can use a mesh without faces, and every format reads an empty or
  // all-comment file as one; said here, where the file is known.
  if (mesh.faceCount() == 0)
    meshio::fail(path, 0, "", "the file holds no faces (" + std::to_string(mesh.positions.size()) +
                                  " vertices); expected a mesh with at least one face");
  return mesh;
}

PointCloud readPointCloud(const std::string& path) {
  const std::string ext = lowercaseExtension(path);
  if (ext != ".ply" && ext != ".obj")
    meshio::fail(path, 0, "",
                 (ext.empty() ? std::string("point cloud file has no extension")
                              : "unsupported point cloud file extension '" + ext + "'") +
                     "; expected .ply or .obj (case-insensitive)");
  requireReadableFile(path, "point cloud", "PLY or OBJ");
  PointCloud cloud = ext == ".ply" ? meshio::readPlyPoints(path) : meshio::readObjPoints(path);
  const std::string element = ext == ".ply" ? "vertex element" : "v statements";
  if (cloud.positions.empty())
    meshio::fail(path, 0, element, "the file holds no points; expected a point cloud");
  for (size_t i = 0; i < cloud.normals.size(); ++i) {
    const Vec3f& n = cloud.normals[i];
    const float l = length(n);
    if (!(l > 0) || !std::isfinite(l))
      meshio::fail(path, 0, (ext == ".ply" ? "vertex " : "normal ") + std::to_string(i),
                   "the normal has zero length; expected normals of non-zero length, or none at all");
    cloud.normals[i] = n / l;
  }
  return cloud;
}

}  // namespace geri
