#include "geri/scene/geometry_ops.h"

#include "geometry_ops_internal.h"
#include "geometry_ops_members.h"
#include "height_field.h"

#include <cstdint>
#include <filesystem>
#include <limits>

namespace geri {

namespace {

// "value 9 is out of range; expected 1 to 8", or the declaration's own message.
std::string rangeProblem(const OpOption& option, const std::string& value) {
  if (option.rangeMessage) return option.rangeMessage;
  return "value " + value + " is out of range; expected " + option.rangeText();
}

// Sets each declared option the node gives (ObjectReader has refused any other key).
template <class Options>
class OptionReader {
 public:
  OptionReader(const detail::ObjectReader& reader, Options& options) : reader_(reader), options_(options) {}

  template <class T>
  void operator()(const OpOption& option, T& member) {
    if (option.internal) return;
    std::optional<detail::Node> v;
    if (option.required)
      v = reader_.get(option.key);
    else
      v = reader_.optional(option.key);
    if (v) read(option, *v, member);
  }

 private:
  template <class T>
  void read(const OpOption& option, const detail::Node& v, T& member) {
    if constexpr (std::is_same_v<T, bool>) {
      member = v.boolean() != option.negated;
    } else if constexpr (std::is_enum_v<T>) {
      std::vector<std::string> names;
      for (const OpOption::Choice& c : option.choices) names.push_back(c.name);
      const std::string name = v.choice(names, option.noun ? option.noun : option.key);
      for (const OpOption::Choice& c : option.choices)
        if (name == c.name) member = T(c.value);
    } else if constexpr (std::is_integral_v<T>) {
      const int64_t x = v.integer(std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max());
      if (!option.accepts(double(x))) v.fail(rangeProblem(option, std::to_string(x)));
      member = T(x);
    } else if constexpr (std::is_floating_point_v<T>) {
      const double x = v.number();
      if (!option.accepts(x)) v.fail(rangeProblem(option, OpOption::format(x)));
      member = T(x);
    } else if constexpr (std::is_same_v<T, std::vector<Crease>>) {
      v.expectArray();
      for (size_t i = 0; i < v.size(); ++i) {
        const detail::Node c = v.element(i);
        c.expectArray();
        if (c.size() != 3) c.fail("expected [vertex, vertex, sharpness]");
        const uint32_t a = vertex(c.element(0)), b = vertex(c.element(1));
        if (a == b) c.fail("a crease needs two different vertices");
        member.push_back({a, b, sharpness(option, c.element(2))});
      }
    } else if constexpr (std::is_same_v<T, std::vector<CornerSharpness>>) {
      v.expectArray();
      for (size_t i = 0; i < v.size(); ++i) {
        const detail::Node c = v.element(i);
        c.expectArray();
        if (c.size() != 2) c.fail("expected [vertex, sharpness]");
        member.push_back({vertex(c.element(0)), sharpness(option, c.element(1))});
      }
    } else if constexpr (std::is_same_v<T, std::shared_ptr<const HeightField>>) {
      // Relative to the file the op was read from (the scene), else to the working directory.
      std::filesystem::path path = v.nonEmptyString();
      if (path.is_relative() && !reader_.node().file().empty())
        path = std::filesystem::path(reader_.node().file()).parent_path() / path;
      const std::string normal = path.lexically_normal().string();
      std::error_code ec;
      if (!std::filesystem::is_regular_file(normal, ec))
        v.fail("displacement texture \"" + normal + "\" does not exist or is not a file");
      member = detail::readHeightField(normal, v.location());
      if constexpr (std::is_same_v<Options, DisplaceOptions>) options_.texturePath = normal;
    } else {
      static_assert(detail::kUnhandledOptionMember<T>, "the parser cannot read this option");
    }
  }

  static uint32_t vertex(const detail::Node& v) { return uint32_t(v.integer(0, 0xFFFFFFFEll)); }
  static float sharpness(const OpOption& option, const detail::Node& v) {
    const double x = v.number();
    if (!option.accepts(x)) v.fail(rangeProblem(option, OpOption::format(x)));
    return float(x);
  }

  const detail::ObjectReader& reader_;
  Options& options_;
};

// What one option's value may be, for the docs' type column.
template <class T>
std::string typeText(const OpOption& option) {
  if (option.type) return option.type;
  std::string text;
  if constexpr (std::is_same_v<T, bool>) {
    text = "boolean";
  } else if constexpr (std::is_enum_v<T>) {
    for (const OpOption::Choice& c : option.choices) text += (text.empty() ? "`\"" : ", `\"") + std::string(c.name) + "\"`";
  } else {
    text = detail::optionKind<T>() == GeometryOpParameter::Kind::Integer ? "integer" : "number";
    if (option.bounded()) text += " " + option.rangeText();
  }
  return text;
}

// The value the options struct starts with, for the docs' default column.
template <class T>
std::string defaultText(const OpOption& option, const T& initial) {
  if (option.required) return "required";
  if (option.unset) return option.unset;
  if constexpr (std::is_same_v<T, bool>) {
    return (initial != option.negated) ? "true" : "false";
  } else if constexpr (std::is_enum_v<T>) {
    return "`\"" + std::string(option.choiceName(int(initial))) + "\"`";
  } else if constexpr (std::is_arithmetic_v<T>) {
    return OpOption::format(double(initial));
  } else {
    throw std::logic_error(std::string("option ") + option.key + " needs unsetMeans() or mandatory()");
  }
}

template <class Op>
GeometryOpSpec specFor() {
  GeometryOpSpec spec;
  spec.op = Op::kName;
  spec.help = Op::kSummary;
  spec.fromPoints = std::is_same_v<Op, ReconstructOp>;
  const decltype(Op::options) defaults{};
  forEachOption(defaults, [&](const OpOption& option, const auto& initial) {
    using T = std::decay_t<decltype(initial)>;
    if (option.internal) return;
    spec.parameters.push_back(
        {option.key, detail::optionKind<T>(), option.help, typeText<T>(option), defaultText(option, initial)});
  });
  return spec;
}

std::vector<std::string> keysOf(const GeometryOpSpec& spec) {
  std::vector<std::string> keys{"op"};
  for (const GeometryOpParameter& p : spec.parameters) keys.push_back(p.key);
  return keys;
}

const GeometryOpSpec& specOf(const std::string& op) {
  for (const GeometryOpSpec& s : geometryOpSpecs())
    if (s.op == op) return s;
  throw std::logic_error("no spec for op " + op);
}

// What must hold between options, once each is in its range.
void checkTogether(const detail::Node& node, const SubdivideOptions& s) {
  const bool approximating = s.scheme == SubdivisionScheme::CatmullClark || s.scheme == SubdivisionScheme::Loop;
  if (s.limitNormals && !approximating)
    node.member("limit_normals").fail("limit normals exist for catmull-clark and loop only");
  if (s.scheme == SubdivisionScheme::Butterfly && (!s.creases.empty() || !s.corners.empty() || !std::isnan(s.creaseAngle)))
    node.fail("butterfly subdivision takes no creases, corners or crease_angle");
}

void checkTogether(const detail::Node& node, const SimplifyOptions& s) {
  const int targets = int(s.targetFaces > 0) + int(!std::isnan(s.ratio)) + int(!std::isnan(s.maxError));
  if (targets != 1) node.fail("simplify needs exactly one of \"target_faces\", \"ratio\" or \"max_error\"");
}

void checkTogether(const detail::Node&, const CurvatureOptions&) {}

void checkTogether(const detail::Node& node, const DisplaceOptions& d) {
  if (d.edgeLength > 0 && d.edgePixels > 0) node.member("edge_pixels").fail("give \"edge_length\" or \"edge_pixels\", not both");
}

void checkTogether(const detail::Node& node, const ReconstructOptions& r) {
  if (r.levels > 0 && !std::isnan(r.resolution)) node.member("resolution").fail("give \"levels\" or \"resolution\", not both");
}

void checkTogether(const detail::Node& node, const RemeshOptions& r) {
  if (r.targetFaces > 0 && !std::isnan(r.edgeLength))
    node.member("target_faces").fail("give \"edge_length\" or \"target_faces\", not both");
}

void checkTogether(const detail::Node& node, const SmoothOptions& s) {
  if (s.method != SmoothMethod::Taubin) {
    if (!std::isnan(s.mu)) node.member("mu").fail("mu is taubin's second step; laplacian and cotan take lambda only");
    if (s.weights != SmoothWeights::Unset)
      node.member("weights").fail("weights choose taubin's operator; laplacian is uniform and cotan cotangent by name");
  } else if (!taubinMuAccepted(s)) {
    node.member("mu").fail("value " + OpOption::format(s.mu) + " is out of range; " + taubinMuRangeText(s));
  }
  if (!s.keepCreases && !std::isnan(s.creaseAngle))
    node.member("crease_angle").fail("crease_angle says which creases stay; with smooth_creases none do");
}

template <class Op>
Op readOp(const detail::Node& node) {
  detail::ObjectReader o(node, keysOf(specOf(Op::kName)));
  o.finish();
  Op op;
  forEachOption(op.options, OptionReader<decltype(op.options)>(o, op.options));
  checkTogether(node, op.options);
  return op;
}

}  // namespace

const std::vector<GeometryOpSpec>& geometryOpSpecs() {
  static const std::vector<GeometryOpSpec> specs = [] {
    std::vector<GeometryOpSpec> all;
    forEachOpType([&](auto op) { all.push_back(specFor<decltype(op)>()); });
    return all;
  }();
  return specs;
}

std::string geometryOpOptionsTable(const GeometryOpSpec& spec) {
  std::string table = "| key | type | default | meaning |\n|---|---|---|---|\n";
  for (const GeometryOpParameter& p : spec.parameters)
    table += "| `" + p.key + "` | " + p.type + " | " + p.defaultValue + " | " + p.help + " |\n";
  return table;
}

namespace detail {

GeometryOp readGeometryOp(const Node& node) {
  node.expectObject();
  if (!node.value().contains("op")) node.fail("missing required key \"op\"");
  std::vector<std::string> ops;
  for (const GeometryOpSpec& s : geometryOpSpecs()) ops.push_back(s.op);
  const std::string name = node.member("op").choice(ops, "geometry op");
  std::optional<GeometryOp> op;
  forEachOpType([&](auto type) {
    using Op = decltype(type);
    if (name == Op::kName) op = readOp<Op>(node);
  });
  return *op;
}

}  // namespace detail

GeometryOp parseGeometryOpOptions(const std::string& jsonText, const std::string& origin) {
  const detail::JsonDocument doc = detail::parseJsonDocument(jsonText, origin);
  try {
    return detail::readGeometryOp(detail::Node(doc, origin, doc.root, ""));
  } catch (const InputError& e) {
    // The JSON was made from options: name the option, not a line of text nobody wrote.
    SourceLocation where{origin, 0, 0, ""};
    std::string key = e.where().element;
    for (char& c : key)
      if (c == '_') c = '-';
    if (!key.empty()) where.element = "--" + key.substr(0, key.find_first_of(".["));
    throw InputError(where, e.problem());
  }
}

}  // namespace geri
