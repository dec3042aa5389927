// How a geometry op declares its options, once, next to its options struct: each option's key
// (as scene files write it; `geri mesh` writes it with dashes), help text, accepted range or
// choices, and the struct member it sets (whose initialiser is its default). The scene parser,
// the `geri mesh` options and their --help, the geometry cache key and the docs' options tables
// are all made from these declarations by visiting them: `forEachOption(options, visit)` calls
// `visit(const OpOption&, member&)` once per option, in the order the docs list them.
#pragma once

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace geri {

struct OpOption {
  struct Choice {
    const char* name;
    int value;  // the enum's value
  };

  const char* key;   // "crease_angle"
  const char* help;  // what it does: the docs' "meaning" column and the --help text
  // Numbers and integers: the accepted values, lo..hi, each end open or closed. The op's own
  // check accepts exactly these (tests hold both to the declaration).
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;
  std::vector<Choice> choices;  // an enum's names as the scene file writes them
  const char* noun = nullptr;   // a choice's name in "unknown NOUN \"x\"" (default: the key)
  // The default, when the member's initial value is not a value but means "not given" (NaN, 0).
  const char* unset = nullptr;
  const char* type = nullptr;  // the docs' type column where the kind and range do not say it
  // The parser's message for a value out of range, where a plain "expected lo to hi" would not
  // say what leaving it out does.
  const char* rangeMessage = nullptr;
  bool negated = false;   // a flag that clears the member: keep_outliers sets removeOutliers = false
  bool required = false;  // the op needs it (there is no default)
  // Not a key of the scene format: the program sets it and the op reads it, so it is keyed.
  bool internal = false;

  OpOption(const char* key_, const char* help_) : key(key_), help(help_) {}

  OpOption& between(double lo_, double hi_) {
    lo = lo_, hi = hi_;
    return *this;
  }
  OpOption& above(double lo_) {  // lo < value
    lo = lo_, loOpen = true;
    return *this;
  }
  OpOption& atLeast(double lo_) {
    lo = lo_;
    return *this;
  }
  OpOption& open(bool lo_, bool hi_) {
    loOpen = lo_, hiOpen = hi_;
    return *this;
  }
  OpOption& oneOf(std::vector<Choice> c, const char* noun_ = nullptr) {
    choices = std::move(c), noun = noun_;
    return *this;
  }
  OpOption& unsetMeans(const char* text) {
    unset = text;
    return *this;
  }
  OpOption& typeText(const char* text) {
    type = text;
    return *this;
  }
  OpOption& outOfRange(const char* message) {
    rangeMessage = message;
    return *this;
  }
  OpOption& clears() {
    negated = true;
    return *this;
  }
  OpOption& mandatory() {
    required = true;
    return *this;
  }
  OpOption& notAKey() {
    internal = true;
    return *this;
  }

  bool bounded() const { return std::isfinite(lo) || std::isfinite(hi); }
  bool accepts(double v) const {
    return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
  }
  // "1 to 8", "in (0, 1]", "≥ 0", "> 0"; empty when unbounded.
  std::string rangeText() const {
    const bool hasLo = std::isfinite(lo), hasHi = std::isfinite(hi);
    if (hasLo && hasHi) {
      if (!loOpen && !hiOpen) return format(lo) + " to " + format(hi);
      return std::string("in ") + (loOpen ? "(" : "[") + format(lo) + ", " + format(hi) + (hiOpen ? ")" : "]");
    }
    if (hasLo) return (loOpen ? "> " : "≥ ") + format(lo);
    if (hasHi) return (hiOpen ? "< " : "≤ ") + format(hi);
    return "";
  }
  const char* choiceName(int value) const {
    for (const Choice& c : choices)
      if (c.value == value) return c.name;
    return "";
  }

  // Six significant digits, as the scene loader's messages write numbers, with a plain exponent
  // (1e6, 1e-4 rather than 1e+06, 1e-04).
  static std::string format(double v) {
    std::ostringstream s;
    s << v;
    std::string text = s.str();
    const size_t e = text.find('e');
    if (e == std::string::npos) return text;
    std::string exponent = text.substr(e + 1);
    const bool negative = exponent[0] == '-';
    exponent.erase(0, exponent.find_first_not_of("+-0"));
    return text.substr(0, e + 1) + (negative ? "-" : "") + (exponent.empty() ? "0" : exponent);
  }
};

}  // namespace geri
