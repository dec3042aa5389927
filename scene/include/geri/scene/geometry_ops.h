// The geometry operations a scene object's "geometry" list may hold, and their parameters:
// parsed here for both the scene loader and `geri mesh OP`, so each key is read one way. Every
// op's options are declared once, beside its options struct (forEachOption in simplify.h,
// subdivide.h, ...); the parser, the descriptions below (the `geri mesh` options and --help),
// the geometry cache key and the docs' options tables are made from those declarations.
#pragma once

#include "geri/geometry/pipeline.h"

#include <string>
#include <vector>

namespace geri {

// One option as the command line and the docs describe it, made from its declaration.
struct GeometryOpParameter {
  enum class Kind { Number, Integer, Boolean, String, Array };
  std::string key;  // as in the scene file: "crease_angle" (the command line writes --crease-angle)
  Kind kind;
  std::string help;          // what it does
  std::string type;          // the docs' type column: "integer 1 to 8", "`\"qem\"`, `\"ddem\"`"
  std::string defaultValue;  // the docs' default column, from the options struct: "1", "`\"qem\"`", "none"
};

struct GeometryOpSpec {
  std::string op;
  std::string help;
  bool fromPoints = false;  // the op makes a mesh from a point cloud
  std::vector<GeometryOpParameter> parameters;
};

const std::vector<GeometryOpSpec>& geometryOpSpecs();

// The op's options as the Markdown table of docs/scene-format.md: a header line, a rule, one
// row per option (`key` | type | default | meaning), each line ending in a newline.
std::string geometryOpOptionsTable(const GeometryOpSpec& spec);

// Parses one op given as command-line options and gathered into a JSON object, e.g.
// {"op": "subdivide", "scheme": "loop", "levels": 2}, by the same rules as a scene file's
// "geometry" entries. Throws InputError naming `origin` and the option (--levels) for an
// unknown parameter, a wrong type or value.
GeometryOp parseGeometryOpOptions(const std::string& jsonText, const std::string& origin);

}  // namespace geri
