#include "geometry_cache.h"

#include "geometry_ops_members.h"

#include <xxhash.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>
#include <type_traits>
#include <unistd.h>

namespace geri::detail {

namespace {

namespace fs = std::filesystem;

// Bump when the entry layout changes, or when an op's output changes for the same input and
// parameters (a fixed bug, a new attribute): every older entry then misses.
// 2: point-cloud inputs, reconstruct, reports' point counts; 3: ops keyed from their options'
// declarations (names and keys hashed with the values); 4: vertex colours.
constexpr uint32_t kFormatVersion = 4;
constexpr char kMagic[8] = {'G', 'E', 'R', 'I', 'G', 'E', 'O', 'C'};
constexpr uint32_t kByteOrderMark = 0x01020304;
// magic, version, byte-order mark, key, payload size, checksum
constexpr size_t kHeaderSize = 8 + 4 + 4 + 16 + 8 + 16;

static_assert(sizeof(Vec3f) == 12 && sizeof(Vec2f) == 8, "vectors are stored as packed floats");

// Where the bytes go: the entry file's buffer, or the key's hash state. One serialisation
// serves both, so the key covers exactly what an entry stores of the input.
class Sink {
 public:
  virtual ~Sink() = default;
  virtual void put(const void* data, size_t size) = 0;

  template <class T>
  void value(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(&v, sizeof v);
  }
  void text(const std::string& s) {
    value(uint64_t(s.size()));
    put(s.data(), s.size());
  }
  template <class T>
  void array(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    value(uint64_t(v.size()));
    put(v.data(), v.size() * sizeof(T));
  }
};

class StringSink : public Sink {
 public:
  void put(const void* data, size_t size) override { bytes.append(static_cast<const char*>(data), size); }
  std::string bytes;
};

class HashSink : public Sink {
 public:
  HashSink() : state_(XXH3_createState()) {
    if (!state_ || XXH3_128bits_reset(state_) == XXH_ERROR) throw std::bad_alloc();
  }
  ~HashSink() override { XXH3_freeState(state_); }
  HashSink(const HashSink&) = delete;
  HashSink& operator=(const HashSink&) = delete;
  void put(const void* data, size_t size) override { XXH3_128bits_update(state_, data, size); }
  std::array<uint8_t, 16> digest() const {
    XXH128_canonical_t canonical;
    XXH128_canonicalFromHash(&canonical, XXH3_128bits_digest(state_));
    std::array<uint8_t, 16> out;
    std::memcpy(out.data(), canonical.digest, 16);
    return out;
  }

 private:
  XXH3_state_t* state_;
};

std::array<uint8_t, 16> checksum(const char* data, size_t size) {
  XXH128_canonical_t canonical;
  XXH128_canonicalFromHash(&canonical, XXH3_128bits(data, size));
  std::array<uint8_t, 16> out;
  std::memcpy(out.data(), canonical.digest, 16);
  return out;
}

template <class T>
void corner(Sink& s, const CornerAttribute<T>& a) {
  s.array(a.values);
  s.array(a.indices);
}

void mesh(Sink& s, const PolygonMesh& m) {
  s.array(m.positions);
  s.array(m.faceSizes);
  s.array(m.faceIndices);
  corner(s, m.normals);
  corner(s, m.uvs);
  corner(s, m.colors);
  s.array(m.faceMaterials);
  s.value(uint64_t(m.materials.size()));
  for (const MeshMaterial& mm : m.materials) {
    s.text(mm.name);
    s.value(mm.ka);
    s.value(mm.kd);
    s.value(mm.ks);
    s.value(mm.shininess);
    s.value(mm.emission);
  }
  s.value(uint64_t(m.vertexAttributes.size()));
  for (const VertexAttribute& a : m.vertexAttributes) {
    s.text(a.name);
    s.value(int32_t(a.components));
    s.array(a.values);
  }
}

// Each op by its name, then every option its declaration lists (forEachOption: scene keys and
// the members the program sets alike), each by its key and value. A declared member of a type
// not handled here does not compile.
class OptionKeyWriter {
 public:
  explicit OptionKeyWriter(Sink& s) : s_(s) {}

  template <class T>
  void operator()(const OpOption& option, const T& member) {
    s_.text(option.key);
    if constexpr (std::is_same_v<T, bool>) {
      s_.value(uint8_t(member));
    } else if constexpr (std::is_enum_v<T>) {
      s_.value(int32_t(member));
    } else if constexpr (std::is_integral_v<T>) {
      s_.value(int64_t(member));
    } else if constexpr (std::is_floating_point_v<T>) {
      s_.value(member);
    } else if constexpr (std::is_same_v<T, std::vector<Crease>>) {
      s_.value(uint64_t(member.size()));
      for (const Crease& c : member) s_.value(c.v0), s_.value(c.v1), s_.value(c.sharpness);
    } else if constexpr (std::is_same_v<T, std::vector<CornerSharpness>>) {
      s_.value(uint64_t(member.size()));
      for (const CornerSharpness& c : member) s_.value(c.vertex), s_.value(c.sharpness);
    } else if constexpr (std::is_same_v<T, std::shared_ptr<const HeightField>>) {
      // The texture by its values, not its path: an edited image misses, a moved one hits.
      s_.value(uint8_t(member != nullptr));
      if (member) {
        s_.value(int32_t(member->width));
        s_.value(int32_t(member->height));
        s_.array(member->values);
      }
    } else {
      static_assert(kUnhandledOptionMember<T>, "the cache key cannot hold this option");
    }
  }

 private:
  Sink& s_;
};

void op(Sink& s, const GeometryOp& any) {
  std::visit(
      [&s](const auto& o) {
        s.text(std::decay_t<decltype(o)>::kName);
        forEachOption(o.options, OptionKeyWriter(s));
      },
      any);
}

void reports(Sink& s, const std::vector<StageReport>& rs) {
  s.value(uint64_t(rs.size()));
  for (const StageReport& r : rs) {
    s.text(r.op);
    s.value(uint64_t(r.facesIn));
    s.value(uint64_t(r.pointsIn));
    s.value(uint64_t(r.facesOut));
    s.value(r.seconds);
    s.text(r.details);
  }
}

// Reads what the sinks wrote, refusing to read past the end or to allocate more than is there.
class Source {
 public:
  Source(const char* data, size_t size) : data_(data), end_(data + size) {}

  template <class T>
  T value() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    take(&v, sizeof v);
    return v;
  }
  std::string text() {
    const uint64_t n = count(1);
    std::string s(data_, static_cast<size_t>(n));
    data_ += n;
    return s;
  }
  template <class T>
  std::vector<T> array() {
    const uint64_t n = count(sizeof(T));
    std::vector<T> v(static_cast<size_t>(n));
    take(v.data(), size_t(n) * sizeof(T));
    return v;
  }
  // A count of elements of `size` bytes each, checked against the bytes that are left.
  uint64_t count(size_t size) {
    const uint64_t n = value<uint64_t>();
    if (n > uint64_t(end_ - data_) / size) throw std::runtime_error("a count runs past the end of the file");
    return n;
  }
  bool atEnd() const { return data_ == end_; }

 private:
  void take(void* out, size_t size) {
    if (size > size_t(end_ - data_)) throw std::runtime_error("the file ends too early");
    if (size == 0) return;  // an empty array's data() may be null, which memcpy may not be given
    std::memcpy(out, data_, size);
    data_ += size;
  }
  const char* data_;
  const char* end_;
};

template <class T>
void readCorner(Source& in, CornerAttribute<T>& a) {
  a.values = in.array<T>();
  a.indices = in.array<uint32_t>();
}

void check(bool ok, const char* what) {
  if (!ok) throw std::runtime_error(std::string("inconsistent mesh: ") + what);
}

template <class T>
void checkCorner(const CornerAttribute<T>& a, const PolygonMesh& m, const char* what) {
  if (a.indices.empty()) {
    check(a.values.empty() || a.values.size() == m.positions.size(), what);
    return;
  }
  check(a.indices.size() == m.cornerCount(), what);
  for (uint32_t i : a.indices) check(i < a.values.size(), what);
}

PolygonMesh readMesh(Source& in) {
  PolygonMesh m;
  m.positions = in.array<Vec3f>();
  m.faceSizes = in.array<uint32_t>();
  m.faceIndices = in.array<uint32_t>();
  readCorner(in, m.normals);
  readCorner(in, m.uvs);
  readCorner(in, m.colors);
  m.faceMaterials = in.array<int32_t>();
  const uint64_t materials = in.count(4);
  for (uint64_t i = 0; i < materials; ++i) {
    MeshMaterial mm;
    mm.name = in.text();
    mm.ka = in.value<Vec3f>();
    mm.kd = in.value<Vec3f>();
    mm.ks = in.value<Vec3f>();
    mm.shininess = in.value<float>();
    mm.emission = in.value<Vec3f>();
    m.materials.push_back(mm);
  }
  const uint64_t attributes = in.count(4);
  for (uint64_t i = 0; i < attributes; ++i) {
    VertexAttribute a;
    a.name = in.text();
    a.components = in.value<int32_t>();
    a.values = in.array<float>();
    check(a.components >= 1 && a.components <= 64, "an attribute's component count");
    check(a.values.size() == size_t(a.components) * m.positions.size(), "an attribute's size");
    m.vertexAttributes.push_back(std::move(a));
  }
  uint64_t corners = 0;
  for (uint32_t n : m.faceSizes) {
    check(n >= 3, "a face of fewer than 3 corners");
    corners += n;
  }
  check(corners == m.faceIndices.size(), "face sizes and corner count");
  for (uint32_t v : m.faceIndices) check(v < m.positions.size(), "a vertex index");
  checkCorner(m.normals, m, "normals");
  checkCorner(m.uvs, m, "UVs");
  checkCorner(m.colors, m, "colours");
  check(m.faceMaterials.empty() || m.faceMaterials.size() == m.faceCount(), "face materials");
  for (int32_t f : m.faceMaterials) check(f >= -1 && f < int64_t(m.materials.size()), "a face material");
  return m;
}

std::vector<StageReport> readReports(Source& in) {
  std::vector<StageReport> rs(size_t(in.count(8)));
  for (StageReport& r : rs) {
    r.op = in.text();
    r.facesIn = size_t(in.value<uint64_t>());
    r.pointsIn = size_t(in.value<uint64_t>());
    r.facesOut = size_t(in.value<uint64_t>());
    r.seconds = in.value<double>();
    r.details = in.text();
  }
  return rs;
}

// A name no other writer, thread or process, on any node, will pick at the same moment.
std::string temporaryName(const GeometryCacheKey& key) {
  static std::atomic<uint64_t> counter{0};
  static const uint64_t salt = std::random_device()();
  char host[64] = "";
  ::gethostname(host, sizeof host - 1);
  std::ostringstream name;
  name << "." << key.hex() << ".tmp" << ::getpid() << "-" << host << "-" << std::hex << salt << "-" << counter++;
  return name.str();
}

}  // namespace

std::string GeometryCacheKey::hex() const {
  static const char digits[] = "0123456789abcdef";
  std::string s;
  for (uint8_t b : bytes) s += digits[b >> 4], s += digits[b & 15];
  return s;
}

namespace {

// A point cloud as an input: its own tag first, so that it never keys like a mesh.
void mesh(HashSink& h, const PointCloud& cloud) {
  h.value(uint32_t(0x636c6f75));  // "clou"
  h.array(cloud.positions);
  h.array(cloud.normals);
}

template <class Input>
GeometryCacheKey keyOf(const Input& input, const std::vector<GeometryOp>& ops, const std::vector<double>& context) {
  HashSink h;
  h.put(kMagic, sizeof kMagic);
  h.value(kFormatVersion);
  mesh(h, input);
  h.value(uint64_t(ops.size()));
  for (const GeometryOp& o : ops) op(h, o);
  h.array(context);
  GeometryCacheKey key;
  key.bytes = h.digest();
  return key;
}

}  // namespace

GeometryCacheKey geometryCacheKey(const PolygonMesh& input, const std::vector<GeometryOp>& ops,
                                  const std::vector<double>& context) {
  return keyOf(input, ops, context);
}

GeometryCacheKey geometryCacheKey(const PointCloud& input, const std::vector<GeometryOp>& ops,
                                  const std::vector<double>& context) {
  return keyOf(input, ops, context);
}

std::string geometryCacheEntry(const GeometryCacheKey& key, const std::string& payload) {
  StringSink file;
  file.bytes.reserve(kHeaderSize + payload.size());
  file.put(kMagic, sizeof kMagic);
  file.value(kFormatVersion);
  file.value(kByteOrderMark);
  file.put(key.bytes.data(), 16);
  file.value(uint64_t(payload.size()));
  const std::array<uint8_t, 16> sum = checksum(payload.data(), payload.size());
  file.put(sum.data(), 16);
  file.bytes += payload;
  return std::move(file.bytes);
}

std::string encodeCachedGeometry(const GeometryCacheKey& key, const CachedGeometry& entry) {
  StringSink payload;
  reports(payload, entry.reports);
  mesh(payload, entry.mesh);
  return geometryCacheEntry(key, payload.bytes);
}

CachedGeometry decodeCachedGeometry(const std::string& bytes, const GeometryCacheKey& key) {
  if (bytes.size() < kHeaderSize) throw std::runtime_error("too short for a geometry cache entry");
  Source header(bytes.data(), kHeaderSize);
  char magic[8];
  for (char& c : magic) c = header.value<char>();
  if (std::memcmp(magic, kMagic, 8) != 0) throw std::runtime_error("not a geometry cache entry");
  const uint32_t version = header.value<uint32_t>();
  if (version != kFormatVersion)
    throw std::runtime_error("format version " + std::to_string(version) + ", expected " + std::to_string(kFormatVersion));
  if (header.value<uint32_t>() != kByteOrderMark) throw std::runtime_error("written on a machine of another byte order");
  GeometryCacheKey stored;
  for (uint8_t& b : stored.bytes) b = header.value<uint8_t>();
  if (!(stored == key)) throw std::runtime_error("holds the entry " + stored.hex() + ", not " + key.hex());
  const uint64_t size = header.value<uint64_t>();
  if (size != bytes.size() - kHeaderSize)
    throw std::runtime_error("truncated or extended: " + std::to_string(bytes.size() - kHeaderSize) +
                             " bytes after the header, expected " + std::to_string(size));
  std::array<uint8_t, 16> sum;
  for (uint8_t& b : sum) b = header.value<uint8_t>();
  if (sum != checksum(bytes.data() + kHeaderSize, size_t(size))) throw std::runtime_error("checksum mismatch");
  Source payload(bytes.data() + kHeaderSize, size_t(size));
  CachedGeometry entry;
  entry.reports = readReports(payload);
  entry.mesh = readMesh(payload);
  if (!payload.atEnd()) throw std::runtime_error("bytes left over after the mesh");
  return entry;
}

std::string geometryCachePath(const std::string& folder, const GeometryCacheKey& key) {
  return (fs::path(folder) / (key.hex() + ".geom")).string();
}

std::optional<CachedGeometry> readCachedGeometry(const std::string& folder, const GeometryCacheKey& key,
                                                 std::string* warning) {
  const std::string path = geometryCachePath(folder, key);
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;  // not cached yet (or not readable, which a write will say)
  std::ostringstream bytes;
  bytes << in.rdbuf();
  try {
    if (in.bad()) throw std::runtime_error("read error");
    return decodeCachedGeometry(bytes.str(), key);
  } catch (const std::bad_alloc&) {
    if (warning) *warning = "geometry cache " + path + ": out of memory reading it; recomputing";
  } catch (const std::exception& e) {
    if (warning) *warning = "geometry cache " + path + " is ignored (" + e.what() + "); recomputing";
  }
  return std::nullopt;
}

bool writeCachedGeometry(const std::string& folder, const GeometryCacheKey& key, const CachedGeometry& entry,
                         std::string* warning) {
  const fs::path target = geometryCachePath(folder, key);
  const fs::path tmp = fs::path(folder) / temporaryName(key);
  std::error_code ec;
  auto fail = [&](const std::string& why) {
    fs::remove(tmp, ec);
    if (warning) *warning = "geometry cache " + target.string() + " was not written: " + why;
    return false;
  };
  fs::create_directories(folder, ec);
  if (ec) return fail("cannot create the folder: " + ec.message());
  const std::string bytes = encodeCachedGeometry(key, entry);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return fail("cannot create " + tmp.string() + ": " + std::strerror(errno));
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out.close();
    if (!out) return fail("cannot write " + tmp.string() + ": " + std::strerror(errno));
  }
  fs::rename(tmp, target, ec);  // atomic: readers see the old entry, none, or the whole new one
  if (ec) return fail("cannot rename " + tmp.string() + " into place: " + ec.message());
  return true;
}

}  // namespace geri::detail
