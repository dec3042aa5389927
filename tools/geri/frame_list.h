// Frame lists as Blender, oiiotool and render farms write them: "1-10x2,15,20-22".
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace geri::cli {

// A --frames value that is not a frame list; its message names the item and the expected form.
struct FrameListError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

// Comma-separated items: N, FIRST-LAST (every frame) or FIRST-LASTxSTEP (FIRST, FIRST + STEP, …
// up to LAST), frames 0 to 9999999; `defaultStep` is the step of FIRST-LAST items without one
// (--frame-step). The frames ascending, each once, however the items overlap. Throws
// FrameListError for an empty item, a reversed range, a zero step or a number out of range.
std::vector<int> parseFrameList(const std::string& text, int defaultStep = 1);

// The shortest list in that syntax for ascending `frames`: runs of three or more frames a
// constant step apart as FIRST-LAST(xSTEP), the others one by one ("" for no frames).
std::string formatFrameList(const std::vector<int>& frames);

}  // namespace geri::cli
