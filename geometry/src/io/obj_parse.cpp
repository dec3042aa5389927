// OBJ statements in two parallel passes over chunks of whole lines: the first counts each
// chunk's 'v', 'vt', 'vn' and 'f' lines and face corners, whose prefix sums say where each chunk's
// values go and how many of each came before it (for relative indices); the second parses every
// chunk straight into its place in the shared arrays. Nothing depends on which thread parses a
// chunk, nor on where the chunks are cut.
//
// Statements are told apart as tinyobjloader tells them (keyword, then a blank; 'usemtl' needs
// none); 'g', 'o', 's', 't', comments and unknown keywords change nothing in the mesh and are
// skipped. What the parser declines, so that read_obj.cpp reads the file through tinyobjloader
// (all of it rare, most of it an error there or in geri's checks before it):
//  - a NUL byte, or a '\r' not followed by '\n' (tinyobjloader ends a line there, geri's checks
//    before it do not);
//  - in 'v', 'vt', 'vn' and 'vp' lines, a value other than a plain decimal number
//    ([+-] digits [. digits] [e|E [+-] digits], a digit before or after the point), one
//    beyond float's range (overflow, or underflow to zero), an exponent beyond ±300, and a '#'
//    before the last coordinate tinyobjloader reads (it takes '#' for a number it cannot read
//    and goes on reading coordinates from the comment);
//  - in 'f', 'l' and 'p' lines, a corner other than i, i/j, i//k or i/j/k with non-zero integers
//    of magnitude below 2^31, a face of fewer than three corners, and any '#'; in 'l' and 'p'
//    lines, a second blank after the keyword;
//  - a uv (normal) index in a file without 'vt' ('vn') lines, unless it resolves to -1;
//  - 'vw' (skin weight) lines; more than 2^31 - 1 vertices, uvs or normals.
#include "obj_parse.h"

#include "readers.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <charconv>
#include <cstring>
#include <limits>
#include <system_error>

namespace geri::meshio {

namespace {

// Every chunk ends with a '\n' (the text's last line, when it has none, is parsed from a copy
// with one), so the scanning below stops at the line's '\n' without looking for the chunk's end.

bool isBlank(char c) { return c == ' ' || c == '\t'; }
bool isDigit(char c) { return static_cast<unsigned char>(c - '0') < 10; }
bool isLineEnd(char c) { return c == '\n' || c == '\r'; }
// Whether a value may end before `c`: a blank or the line's end.
bool endsValue(char c) { return isBlank(c) || isLineEnd(c); }

void skipBlanks(const char*& p) {
  while (isBlank(*p)) ++p;
}

// Moves past the line end at `p`: "\n" or "\r\n".
bool finishLine(const char*& p) {
  if (*p == '\n') {
    ++p;
    return true;
  }
  if (*p == '\r' && p[1] == '\n') {
    p += 2;
    return true;
  }
  return false;
}

// The end of the line from `p` without its "\r\n" or "\n", and `next` after it; nullptr for a
// line holding a '\r' anywhere else.
const char* lineContentEnd(const char* p, const char* end, const char*& next) {
  const auto* newline = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
  if (!newline) return nullptr;  // not reached: a chunk ends with a '\n'
  next = newline + 1;
  const char* contentEnd = newline > p && newline[-1] == '\r' ? newline - 1 : newline;
  return std::memchr(p, '\r', size_t(contentEnd - p)) ? nullptr : contentEnd;
}

bool skipLine(const char*& p, const char* end) {
  const char* next;
  if (!lineContentEnd(p, end, next)) return false;
  p = next;
  return true;
}

// Compares up to the first difference, so never past the line's '\n'.
bool startsWith(const char* p, const char* word) {
  for (; *word; ++word, ++p)
    if (*p != *word) return false;
  return true;
}

enum class Keyword {
  None,  // a blank line
  Vertex,
  Texcoord,
  Normal,
  ParameterVertex,
  SkinWeight,
  Face,
  Line,
  Point,
  UseMaterial,
  MaterialLibrary,
  Other  // comments, groups, objects, smoothing groups, tags, unknown keywords
};

// The statement whose line starts at `p`, told apart as tinyobjloader does; `p` is left after
// its leading blanks and keyword (for 'mtllib', the blank after it too, as tinyobjloader skips it).
Keyword keywordAt(const char*& p) {
  skipBlanks(p);
  switch (*p) {
    case '\n':
    case '\r': return Keyword::None;
    case 'v': {
      if (isBlank(p[1])) {
        p += 1;
        return Keyword::Vertex;
      }
      const char second = p[1];  // a letter below, so p[2] is still on the line
      const Keyword keyword = second == 't'   ? Keyword::Texcoord
                              : second == 'n' ? Keyword::Normal
                              : second == 'p' ? Keyword::ParameterVertex
                              : second == 'w' ? Keyword::SkinWeight
                                              : Keyword::Other;
      if (keyword == Keyword::Other || !isBlank(p[2])) return Keyword::Other;
      p += 2;
      return keyword;
    }
    case 'f':
    case 'l':
    case 'p': {
      if (!isBlank(p[1])) return Keyword::Other;
      const char first = *p++;
      return first == 'f' ? Keyword::Face : first == 'l' ? Keyword::Line : Keyword::Point;
    }
    case 'u':
      if (!startsWith(p, "usemtl")) return Keyword::Other;
      p += 6;
      return Keyword::UseMaterial;
    case 'm':
      if (!startsWith(p, "mtllib") || !isBlank(p[6])) return Keyword::Other;
      p += 7;
      return Keyword::MaterialLibrary;
    default: return Keyword::Other;
  }
}

// 0x80 in each byte of `word` that equals `c`, 0 in the others (exact per byte: adding 0x7F to
// the low seven bits of a byte sets its high bit unless they are all 0, and never carries out).
uint64_t bytesEqual(uint64_t word, char c) {
  constexpr uint64_t kLow = 0x7F7F7F7F7F7F7F7Fu, kOnes = 0x0101010101010101u;
  const uint64_t x = word ^ (kOnes * static_cast<unsigned char>(c));
  return ~(((x & kLow) + kLow) | x) & ~kLow;
}

// Whether the eight bytes of `word` are all ASCII digits: their high nibble is 3, and stays 3
// when 6 is added (0x3A..0x3F become 0x40..0x45; no carry crosses a byte once the first holds).
bool eightDigits(uint64_t word) {
  constexpr uint64_t kHigh = 0xF0F0F0F0F0F0F0F0u, kThrees = 0x3030303030303030u, kSixes = 0x0606060606060606u;
  return (word & kHigh) == kThrees && ((word + kSixes) & kHigh) == kThrees;
}

// The value of eight ASCII digits loaded little-endian (the first digit in the lowest byte),
// in three multiplications instead of eight: pairs of digits (10 a + b) into 16-bit lanes, then
// lanes 1 and 3 take 100 x lanes 0 and 2 plus their own (four-digit groups), joined last.
uint64_t valueOfEightDigits(uint64_t word) {
  word -= 0x3030303030303030u;
  word = (word * 10 + (word >> 8)) & 0x00FF00FF00FF00FFu;
  word *= 1 + (uint64_t(100) << 16);
  return ((word >> 16) & 0xFFFF) * 10000 + ((word >> 48) & 0xFFFF);
}

// Appends the digits at `p` to `mantissa` (wrapping past 19 of them: the callers count): eight
// at a time while eight bytes of the chunk are left (`end`) and all are digits, as in the long
// fractions writers of floats print, then one at a time.
void readDigits(const char*& p, const char* end, uint64_t& mantissa) {
  const char* q = p;
  uint64_t value = mantissa;
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  for (uint64_t word; end - q >= 8 && (std::memcpy(&word, q, sizeof word), eightDigits(word)); q += 8)
    value = value * 100000000 + valueOfEightDigits(word);
#else
  (void)end;
#endif
  for (; isDigit(*q); ++q) value = value * 10 + unsigned(*q - '0');
  p = q;
  mantissa = value;
}

// The exact powers of ten a double holds.
constexpr double kPowersOfTen[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                   1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// The decimal number at `p`, rounded to the nearest float as strtof and std::from_chars round
// it. tinyobjloader's own arithmetic (a double, then a float) gives the same float but for
// values within about 1e-16 (relative) of a midpoint between two floats, about one number in
// 10^8 by chance (none in the files of the test suite and the benchmarks). False for anything but a plain decimal number followed by a blank or the
// line's end, for one beyond float's range, and for an exponent beyond ±300 (tinyobjloader's
// powers of 5 overflow there: 0e500 is NaN to it).
bool readFloat(const char*& p, const char* end, float& out) {
  const char* const start = p;
  const bool negative = *p == '-';
  if (*p == '-' || *p == '+') ++p;
  // All digits go into the mantissa; with more than 19 of them (it may have wrapped) the
  // library's path reads the number instead.
  uint64_t mantissa = 0;
  const char* const integerDigits = p;
  readDigits(p, end, mantissa);
  ptrdiff_t digits = p - integerDigits;
  int exponent = 0;
  if (*p == '.') {
    const char* const fractionDigits = ++p;
    readDigits(p, end, mantissa);
    digits += p - fractionDigits;
    exponent = -int(std::min<ptrdiff_t>(p - fractionDigits, 100000));
  }
  if (digits == 0) return false;
  const bool moreDigits = digits > 19;
  if (*p == 'e' || *p == 'E') {
    ++p;
    const bool negativeExponent = *p == '-';
    if (*p == '-' || *p == '+') ++p;
    if (!isDigit(*p)) return false;
    int written = 0;
    for (; isDigit(*p); ++p) written = std::min(written * 10 + (*p - '0'), 100000);
    if (written > 300) return false;
    exponent += negativeExponent ? -written : written;
  }
  if (!endsValue(*p)) return false;
  if (mantissa == 0 && !moreDigits) {
    out = negative ? -0.0f : 0.0f;
    return true;
  }
  // Clinger's fast path (Clinger 1990, "How to read floating point numbers accurately"): an
  // integer below 2^53 and a power of ten up to 1e22 are exact doubles, so one multiplication
  // or division rounds the value once, to the nearest double. Rounding that double to a float
  // gives the nearest float unless the double is a midpoint between two floats (the midpoints
  // are doubles: a value on either side of one rounds to a double on the same side or onto it),
  // which its 29 low fraction bits tell; those, and values outside float's normal range, take
  // the library's path.
  if (!moreDigits && mantissa <= (uint64_t(1) << 53) && exponent >= -22 && exponent <= 22) {
    const double value = exponent < 0 ? double(mantissa) / kPowersOfTen[-exponent]
                                      : double(mantissa) * kPowersOfTen[exponent];
    uint64_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    constexpr uint64_t kBelowFloat = (uint64_t(1) << 29) - 1, kHalfway = uint64_t(1) << 28;
    if (value >= double(FLT_MIN) && value <= double(FLT_MAX) && (bits & kBelowFloat) != kHalfway) {
      out = negative ? -float(value) : float(value);
      return true;
    }
  }
  float value;
  const auto result = std::from_chars(*start == '+' ? start + 1 : start, p, value, std::chars_format::general);
  if (result.ec != std::errc() || result.ptr != p) return false;
  out = value;
  return true;
}

// A face index as tinyobjloader reads it with atoi, limited to what atoi reads the same way
// in every C library: [+-] digits, non-zero (zero is no OBJ index), magnitude below 2^31.
bool readIndex(const char*& p, int64_t& out) {
  const char* q = p;
  const bool negative = *q == '-';
  if (*q == '-' || *q == '+') ++q;
  uint64_t value = 0;
  const char* const digits = q;
  for (; isDigit(*q); ++q) value = value * 10 + unsigned(*q - '0');  // wraps past 19 digits: counted below
  if (q == digits || q - digits > 10 || value == 0 || value > uint64_t(std::numeric_limits<int32_t>::max()))
    return false;
  p = q;
  out = negative ? -int64_t(value) : int64_t(value);
  return true;
}

// One corner, i, i/j, i//k or i/j/k; a missing j or k is 0.
bool readCorner(const char*& p, int64_t& vertex, int64_t& texcoord, int64_t& normal) {
  texcoord = normal = 0;
  if (!readIndex(p, vertex)) return false;
  if (*p == '/') {
    ++p;
    if (*p == '/') {
      ++p;
      if (!readIndex(p, normal)) return false;
    } else {
      if (!readIndex(p, texcoord)) return false;
      if (*p == '/') {
        ++p;
        if (!readIndex(p, normal)) return false;
      }
    }
  }
  return endsValue(*p);
}

// tinyobjloader's index (its fixIndex): i > 0 is the i-th statement of its kind, i < 0 counts
// back from the last one read before the face; as the bit pattern of its int.
uint32_t resolvedIndex(int64_t index, size_t readBefore) {
  return uint32_t(int32_t(index > 0 ? index - 1 : int64_t(readBefore) + index));
}

struct Counts {
  size_t positions = 0, texcoords = 0, normals = 0, faces = 0, corners = 0;

  Counts& operator+=(const Counts& other) {
    positions += other.positions;
    texcoords += other.texcoords;
    normals += other.normals;
    faces += other.faces;
    corners += other.corners;
    return *this;
  }
  bool operator==(const Counts& other) const {
    return positions == other.positions && texcoords == other.texcoords && normals == other.normals &&
           faces == other.faces && corners == other.corners;
  }
};

// The words of a face line from `p` (its keyword's blank) to its '\n' at `newline`: the bytes
// that are no blank and follow one, eight at a time where eight bytes of the chunk are left
// (`end`); '\r' counts as a blank, as "\r\n" ends a line.
size_t wordsBefore(const char* p, const char* newline, const char* end) {
  const auto isBlankByte = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  size_t words = 0;
  bool previousBlank = true;
#if __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
  for (; newline - p >= 8 || (newline > p && end - p >= 8); p += 8) {
    uint64_t word;
    std::memcpy(&word, p, sizeof word);
    uint64_t blanks = bytesEqual(word, ' ') | bytesEqual(word, '\t') | bytesEqual(word, '\r');
    // The bytes past the line count as blanks: they start no word of it.
    if (newline - p < 8) blanks |= ~uint64_t(0) << (8 * (newline - p)) & 0x8080808080808080u;
    const uint64_t blankBefore = (blanks << 8) | (previousBlank ? 0x80u : 0u);
    const uint64_t starts = ~blanks & blankBefore & 0x8080808080808080u;
    words += ((starts >> 7) * 0x0101010101010101u) >> 56;  // the high bits summed in the top byte
    previousBlank = (blanks >> 63) != 0;
  }
  if (p >= newline) return words;
#else
  (void)end;
#endif
  for (; p < newline; ++p) {
    const bool blank = isBlankByte(*p);
    words += previousBlank && !blank;
    previousBlank = blank;
  }
  return words;
}

// The first pass: a chunk's statements counted, corners as the blank-separated words of 'f'
// lines (what the second pass reads as corners, where it reads the line at all).
Counts countStatements(const char* p, const char* end) {
  Counts counts;
  while (p < end) {
    switch (keywordAt(p)) {
      case Keyword::Vertex: ++counts.positions; break;
      case Keyword::Texcoord: ++counts.texcoords; break;
      case Keyword::Normal: ++counts.normals; break;
      case Keyword::Face: {
        ++counts.faces;
        const auto* newline = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
        counts.corners += wordsBefore(p, newline, end);
        p = newline;
        break;
      }
      default: break;
    }
    p = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p))) + 1;
  }
  return counts;
}

// What a chunk's second pass leaves beside the shared arrays.
struct ChunkResult {
  std::vector<Vec3f> colors;  // while every 'v' of the chunk had them
  bool everyVertexColored = true;
  std::vector<ObjMaterialStatement> materialStatements;  // facesBefore within the chunk
  Counts parsed;
  bool declined = false;
};

// The second pass over one chunk, writing from `first` on (its place in the shared arrays,
// which is also the count of each statement before the chunk).
class ChunkParser {
 public:
  ChunkParser(ObjStatements& out, const Counts& first, const Counts& counted, ChunkResult& result)
      : out_(out), first_(first), counted_(counted), result_(result), parsed_(result.parsed) {}

  bool parse(const char* p, const char* end) {
    while (p < end) {
      bool ok = true;
      switch (keywordAt(p)) {
        case Keyword::None: ok = finishLine(p); break;
        case Keyword::Vertex: ok = vertex(p, end); break;
        case Keyword::Texcoord: ok = texcoord(p, end); break;
        case Keyword::Normal: ok = normal(p, end); break;
        case Keyword::ParameterVertex: {
          float ignored[1];
          ok = values(p, end, ignored, 0, 0) >= 0;
          break;
        }
        case Keyword::SkinWeight: ok = false; break;
        case Keyword::Face: ok = face(p); break;
        case Keyword::Line:
        case Keyword::Point: ok = !isBlank(p[1]) && indicesOnly(p); break;
        case Keyword::UseMaterial: ok = useMaterial(p, end); break;
        case Keyword::MaterialLibrary: ok = materialLibrary(p, end); break;
        case Keyword::Other: ok = skipLine(p, end); break;
      }
      if (!ok) return false;
    }
    return parsed_ == counted_;
  }

 private:
  // Reads the numbers of a line into values[0 .. capacity) (those beyond are checked and
  // dropped) up to the line's end or a '#'; returns how many, or -1 to decline: a bad number,
  // or a '#' before `needed` of them.
  int values(const char*& p, const char* end, float* values, int capacity, int needed) {
    int count = 0;
    for (;;) {
      skipBlanks(p);
      if (isLineEnd(*p)) return finishLine(p) ? count : -1;
      if (*p == '#') return count >= needed && skipLine(p, end) ? count : -1;
      float value;
      if (!readFloat(p, end, value)) return -1;
      if (count < capacity) values[count] = value;
      ++count;
    }
  }

  bool vertex(const char*& p, const char* end) {
    float v[6] = {0, 0, 0, 0, 0, 0};
    const int count = values(p, end, v, 6, 3);
    if (count < 0 || parsed_.positions == counted_.positions) return false;
    out_.positions[first_.positions + parsed_.positions++] = Vec3f(v[0], v[1], v[2]);
    // tinyobjloader keeps colours only when every 'v' has all three (a fourth value alone, w,
    // is no colour).
    if (result_.everyVertexColored) {
      if (count >= 6) {
        result_.colors.emplace_back(v[3], v[4], v[5]);
      } else {
        result_.everyVertexColored = false;
        result_.colors = {};
      }
    }
    return true;
  }

  bool texcoord(const char*& p, const char* end) {
    float t[2] = {0, 0};
    if (values(p, end, t, 2, 2) < 0 || parsed_.texcoords == counted_.texcoords) return false;
    out_.texcoords[first_.texcoords + parsed_.texcoords++] = Vec2f(t[0], t[1]);
    return true;
  }

  bool normal(const char*& p, const char* end) {
    float n[3] = {0, 0, 0};
    if (values(p, end, n, 3, 3) < 0 || parsed_.normals == counted_.normals) return false;
    out_.normals[first_.normals + parsed_.normals++] = Vec3f(n[0], n[1], n[2]);
    return true;
  }

  // A uv or normal index into `indices` (empty: the file has none of that attribute, so only
  // an index that resolves to "none" is read as tinyobjloader reads it).
  static bool storeAttributeIndex(std::vector<uint32_t>& indices, size_t corner, int64_t index, size_t readBefore) {
    const uint32_t resolved = index == 0 ? kObjNoIndex : resolvedIndex(index, readBefore);
    if (indices.empty()) return resolved == kObjNoIndex;
    indices[corner] = resolved;
    return true;
  }

  bool face(const char*& p) {
    if (parsed_.faces == counted_.faces) return false;
    const size_t positionsBefore = first_.positions + parsed_.positions;
    const size_t texcoordsBefore = first_.texcoords + parsed_.texcoords;
    const size_t normalsBefore = first_.normals + parsed_.normals;
    uint32_t corners = 0;
    for (;;) {
      skipBlanks(p);
      if (isLineEnd(*p)) break;
      int64_t v, vt, vn;
      if (!readCorner(p, v, vt, vn) || parsed_.corners == counted_.corners) return false;
      const size_t corner = first_.corners + parsed_.corners++;
      out_.vertexIndices[corner] = resolvedIndex(v, positionsBefore);
      if (!storeAttributeIndex(out_.texcoordIndices, corner, vt, texcoordsBefore) ||
          !storeAttributeIndex(out_.normalIndices, corner, vn, normalsBefore))
        return false;
      ++corners;
    }
    if (corners < 3) return false;
    out_.faceSizes[first_.faces + parsed_.faces++] = corners;
    return finishLine(p);
  }

  // 'l' and 'p': nothing of them is kept, but tinyobjloader fails on an index it cannot read
  // (and, as it skips only the one blank after the keyword, on a line of blanks after it: the
  // caller declines a second blank there).
  static bool indicesOnly(const char*& p) {
    for (;;) {
      skipBlanks(p);
      if (isLineEnd(*p)) return finishLine(p);
      int64_t v, vt, vn;
      if (!readCorner(p, v, vt, vn)) return false;
    }
  }

  // The name as tinyobjloader takes it: the first word after the keyword (perhaps empty).
  bool useMaterial(const char*& p, const char* end) {
    skipBlanks(p);
    const char* const name = p;
    while (!endsValue(*p)) ++p;
    result_.materialStatements.push_back({false, std::string(name, p), parsed_.faces});
    return skipLine(p, end);
  }

  bool materialLibrary(const char*& p, const char* end) {
    const char* next;
    const char* const contentEnd = lineContentEnd(p, end, next);
    if (!contentEnd) return false;
    result_.materialStatements.push_back({true, std::string(p, contentEnd), parsed_.faces});
    p = next;
    return true;
  }

  ObjStatements& out_;
  const Counts first_, counted_;
  ChunkResult& result_;
  Counts& parsed_;
};

// Chunks of about `bytes` bytes of `text` (which ends with a '\n'), each ending just after one.
std::vector<std::string_view> chunksOf(std::string_view text, size_t bytes) {
  std::vector<std::string_view> chunks;
  bytes = std::max<size_t>(bytes, 1);
  for (size_t begin = 0; begin < text.size();) {
    const size_t end = text.size() - begin > bytes ? text.find('\n', begin + bytes - 1) + 1 : text.size();
    chunks.push_back(text.substr(begin, end - begin));
    begin = end;
  }
  return chunks;
}

}  // namespace

bool parseObjStatements(std::string_view text, const ObjParseOptions& options, ObjStatements& out) {
  out = ObjStatements();
  // The last line, when no '\n' ends it, from a copy with one: what tinyobjloader reads the same
  // way (a last "\r" at the end of the text ends its line too, and becomes "\r\n").
  std::string lastLine;
  if (!text.empty() && text.back() != '\n') {
    const size_t start = text.rfind('\n') + 1;  // 0 when there is none
    lastLine = std::string(text.substr(start)) + '\n';
    text = text.substr(0, start);
  }
  std::vector<std::string_view> chunks = chunksOf(text, options.chunkBytes);
  if (!lastLine.empty()) chunks.push_back(lastLine);
  const auto eachChunk = [&](auto work) {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, chunks.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t c = range.begin(); c != range.end(); ++c) work(c, chunks[c].data(), chunks[c].data() + chunks[c].size());
    });
  };

  std::vector<Counts> counted(chunks.size());
  std::atomic<bool> declined{false};
  eachChunk([&](size_t c, const char* begin, const char* end) {
    if (std::memchr(begin, '\0', size_t(end - begin))) declined = true;
    counted[c] = countStatements(begin, end);
  });
  if (declined) return false;
  std::vector<Counts> first(chunks.size());
  Counts total;
  for (size_t c = 0; c < chunks.size(); ++c) {
    first[c] = total;
    total += counted[c];
  }
  // tinyobjloader counts statements in an int.
  constexpr size_t kMaxCount = size_t(std::numeric_limits<int32_t>::max());
  if (total.positions > kMaxCount || total.texcoords > kMaxCount || total.normals > kMaxCount) return false;

  const auto allocate = [](auto& array, size_t count) {
    reserveForFilling(array, count);
    array.resize(count);
  };
  allocate(out.positions, total.positions);
  allocate(out.texcoords, total.texcoords);
  allocate(out.normals, total.normals);
  allocate(out.faceSizes, total.faces);
  allocate(out.vertexIndices, total.corners);
  if (total.texcoords > 0) allocate(out.texcoordIndices, total.corners);
  if (total.normals > 0) allocate(out.normalIndices, total.corners);

  std::vector<ChunkResult> results(chunks.size());
  eachChunk([&](size_t c, const char* begin, const char* end) {
    if (declined.load(std::memory_order_relaxed)) return;  // the result is thrown away
    if (!ChunkParser(out, first[c], counted[c], results[c]).parse(begin, end)) declined = true;
  });
  if (declined) return false;

  bool everyVertexColored = total.positions > 0;
  for (const ChunkResult& result : results) everyVertexColored &= result.everyVertexColored;
  if (everyVertexColored) {
    out.colors.reserve(total.positions);
    for (const ChunkResult& result : results) out.colors.insert(out.colors.end(), result.colors.begin(), result.colors.end());
  }
  for (size_t c = 0; c < chunks.size(); ++c)
    for (ObjMaterialStatement& statement : results[c].materialStatements) {
      statement.facesBefore += first[c].faces;
      out.materialStatements.push_back(std::move(statement));
    }
  return true;
}

}  // namespace geri::meshio
