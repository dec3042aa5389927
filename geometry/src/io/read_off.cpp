// OFF (Geomview Object File Format): a header keyword, the counts, one vertex per line, one face
// per line. Parsed line by line from memory because trailing columns (colours) must be ignored.
#include "readers.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace geri::meshio {

namespace {

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

// Hands out the file's lines one at a time with comments cut off and blank lines skipped,
// and splits the current line into whitespace-separated tokens.
class OffLines {
 public:
  explicit OffLines(std::string_view text) : next_(text.data()), end_(text.data() + text.size()) {}

  // Advances to the next line that has any content; false at the end of the file.
  bool nextContentLine() {
    while (next_ < end_) {
      const char* newline = static_cast<const char*>(std::memchr(next_, '\n', size_t(end_ - next_)));
      const char* lineEnd = newline ? newline : end_;
      ++lineNumber_;
      cursor_ = next_;
      lineEnd_ = lineEnd;
      if (const char* hash = static_cast<const char*>(std::memchr(cursor_, '#', size_t(lineEnd - cursor_))))
        lineEnd_ = hash;
      next_ = newline ? newline + 1 : end_;
      skipBlanks();
      if (cursor_ < lineEnd_) return true;
    }
    return false;
  }

  // The next token on the current line as [begin, end); begin == end when the line is used up.
  std::pair<const char*, const char*> token() {
    skipBlanks();
    const char* begin = cursor_;
    while (cursor_ < lineEnd_ && !isBlank(*cursor_)) ++cursor_;
    return {begin, cursor_};
  }

  bool lineHasMore() {
    skipBlanks();
    return cursor_ < lineEnd_;
  }

  int line() const { return lineNumber_; }
  size_t bytesLeft() const { return size_t(end_ - next_); }

 private:
  void skipBlanks() {
    while (cursor_ < lineEnd_ && isBlank(*cursor_)) ++cursor_;
  }

  const char* next_;
  const char* end_;
  const char* cursor_ = nullptr;
  const char* lineEnd_ = nullptr;
  int lineNumber_ = 0;
};

std::string quoted(std::pair<const char*, const char*> token) {
  constexpr size_t kMaxShown = 40;
  std::string s(token.first, std::min(size_t(token.second - token.first), kMaxShown));
  return "'" + s + (size_t(token.second - token.first) > kMaxShown ? "...'" : "'");
}

}  // namespace

PolygonMesh readOff(const std::string& path, MeshReadWarnings& /*warnings*/) {
  const FileBytes file(path);
  OffLines lines(file.view());

  if (!lines.nextContentLine()) fail(path, 0, "", "file is empty; expected an OFF header");

  // The keyword is optional in practice (some writers omit it); its letters say which optional
  // columns follow x y z: N = a normal, C = a colour (ignored, as any further columns are).
  bool hasNormals = false;
  auto first = lines.token();
  const std::string keyword(first.first, first.second);
  const bool startsWithDigit = !keyword.empty() && (std::isdigit(static_cast<unsigned char>(keyword[0])) != 0);
  if (!startsWithDigit) {
    if (keyword == "OFF" || keyword == "COFF") {
    } else if (keyword == "NOFF" || keyword == "CNOFF" || keyword == "NCOFF") {
      hasNormals = true;
    } else {
      fail(path, lines.line(), "header",
           "unknown header keyword " + quoted(first) +
               "; expected OFF, COFF or NOFF (3-D vertices; 4OFF/nOFF and texture variants are not supported)");
    }
    if (!lines.lineHasMore() && !lines.nextContentLine())
      fail(path, lines.line(), "header", "file ends after the header keyword; expected the counts 'vertices faces edges'");
    first = lines.token();
  }

  long long counts[2] = {0, 0};
  const char* countNames[2] = {"vertex count", "face count"};
  for (int i = 0; i < 2; ++i) {
    const auto tok = i == 0 ? first : lines.token();
    if (tok.first == tok.second)
      fail(path, lines.line(), "header", "missing the " + std::string(countNames[i]) +
                                             "; expected a line 'vertices faces edges'");
    if (!parseInteger(tok.first, tok.second, counts[i]) || counts[i] < 0)
      fail(path, lines.line(), "header",
           "the " + std::string(countNames[i]) + " " + quoted(tok) + " is not a non-negative integer");
  }
  // The edge count (if any) is informational and often wrong in real files: ignored.

  // The shortest vertex line is "0 0 0\n" and the shortest face line "1 0\n": counts that
  // cannot fit in what is left of the file are corrupt, and must not drive an allocation.
  const unsigned long long vertexCount = static_cast<unsigned long long>(counts[0]);
  const unsigned long long faceCount = static_cast<unsigned long long>(counts[1]);
  const unsigned long long left = lines.bytesLeft() + 1;  // the last line may lack its newline
  if (!countFits(vertexCount, 6, left) || !countFits(faceCount, 4, left) ||
      !countFits(vertexCount * 6 + faceCount * 4, 1, left))
    fail(path, lines.line(), "header",
         "header declares " + std::to_string(vertexCount) + " vertices and " + std::to_string(faceCount) +
             " faces, more than the " + std::to_string(left) + " bytes after it can hold");

  if (vertexCount > UINT32_MAX)
    fail(path, lines.line(), "header",
         "header declares " + std::to_string(vertexCount) + " vertices; at most 2^32 - 1 are supported");

  PolygonMesh mesh;
  reserveForFilling(mesh.positions, size_t(vertexCount));
  if (hasNormals) reserveForFilling(mesh.normals.values, size_t(vertexCount));

  const int valuesPerVertex = hasNormals ? 6 : 3;
  for (unsigned long long v = 0; v < vertexCount; ++v) {
    if (!lines.nextContentLine())
      fail(path, lines.line(), "vertex " + std::to_string(v),
           "file ends after " + std::to_string(v) + " of the " + std::to_string(vertexCount) +
               " vertices the header declares");
    float values[6];
    for (int k = 0; k < valuesPerVertex; ++k) {
      const auto tok = lines.token();
      double value;
      if (tok.first == tok.second)
        fail(path, lines.line(), "vertex " + std::to_string(v),
             "vertex line has " + std::to_string(k) + " numbers; expected " +
                 (hasNormals ? "x y z nx ny nz" : "x y z"));
      if (!parseDouble(tok.first, tok.second, value))
        fail(path, lines.line(), "vertex " + std::to_string(v), quoted(tok) + " is not a number; expected a coordinate");
      if (!std::isfinite(value) || !std::isfinite(float(value)))
        fail(path, lines.line(), "vertex " + std::to_string(v), quoted(tok) + " is NaN, infinite or too large for a float; expected a finite number");
      values[k] = float(value);
    }
    mesh.positions.emplace_back(values[0], values[1], values[2]);
    if (hasNormals) mesh.normals.values.emplace_back(values[3], values[4], values[5]);
  }

  reserveForFilling(mesh.faceSizes, size_t(faceCount));
  reserveForFilling(mesh.faceIndices, size_t(faceCount) * 3);
  for (unsigned long long f = 0; f < faceCount; ++f) {
    if (!lines.nextContentLine())
      fail(path, lines.line(), "face " + std::to_string(f),
           "file ends after " + std::to_string(f) + " of the " + std::to_string(faceCount) +
               " faces the header declares");
    const auto sizeToken = lines.token();
    long long size;
    if (!parseInteger(sizeToken.first, sizeToken.second, size) || size < 1)
      fail(path, lines.line(), "face " + std::to_string(f),
           "corner count " + quoted(sizeToken) + " is not a positive integer; expected 'k i0 ... ik-1'");
    for (long long k = 0; k < size; ++k) {
      const auto tok = lines.token();
      long long index;
      if (tok.first == tok.second)
        fail(path, lines.line(), "face " + std::to_string(f),
             "face line ends after " + std::to_string(k) + " of its " + std::to_string(size) + " vertex indices");
      if (!parseInteger(tok.first, tok.second, index))
        fail(path, lines.line(), "face " + std::to_string(f), "vertex index " + quoted(tok) + " is not an integer");
      if (index < 0 || static_cast<unsigned long long>(index) >= vertexCount)
        fail(path, lines.line(), "face " + std::to_string(f),
             "vertex index " + std::to_string(index) + " is out of range; expected 0 up to the vertex count " +
                 std::to_string(vertexCount) + " (exclusive)");
      mesh.faceIndices.push_back(uint32_t(index));
    }
    mesh.faceSizes.push_back(uint32_t(size));
  }
  return mesh;
}

}  // namespace geri::meshio
