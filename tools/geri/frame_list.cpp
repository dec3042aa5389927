#include "frame_list.h"

#include <algorithm>
#include <cstdint>

namespace geri::cli {

namespace {

constexpr int64_t kMaxFrame = 9999999;

// The number filling [begin, end), or -1: digits only, at most 7 of them.
int64_t frameNumber(const std::string& text, size_t begin, size_t end) {
  if (begin >= end || end - begin > 7) return -1;
  int64_t n = 0;
  for (size_t i = begin; i < end; ++i) {
    if (text[i] < '0' || text[i] > '9') return -1;
    n = n * 10 + (text[i] - '0');
  }
  return n;
}

}  // namespace

std::vector<int> parseFrameList(const std::string& text, int defaultStep) {
  std::vector<int> frames;
  size_t begin = 0;
  while (true) {
    const size_t comma = std::min(text.find(',', begin), text.size());
    const std::string item = text.substr(begin, comma - begin);
    auto bad = [&](const std::string& what) -> FrameListError {
      return FrameListError("\"" + text + "\": item \"" + item + "\" " + what +
                            "; expected a frame list such as 1-10x2,15,20-22 (N, FIRST-LAST or FIRST-LASTxSTEP, "
                            "frames 0 to " + std::to_string(kMaxFrame) + ")");
    };
    if (item.empty()) throw bad("is empty");
    const size_t dash = item.find('-'), times = item.find('x');
    if (dash == std::string::npos) {
      if (times != std::string::npos) throw bad("has a step but no range");
      const int64_t n = frameNumber(item, 0, item.size());
      if (n < 0) throw bad("is not a frame number");
      frames.push_back(int(n));
    } else {
      const size_t lastEnd = times == std::string::npos ? item.size() : times;
      const int64_t first = frameNumber(item, 0, dash), last = frameNumber(item, dash + 1, lastEnd);
      if (first < 0 || last < 0) throw bad("is not FIRST-LAST");
      if (last < first) throw bad("ends before it starts (FIRST ≤ LAST)");
      int64_t step = defaultStep;
      if (times != std::string::npos) {
        step = frameNumber(item, times + 1, item.size());
        if (step < 0) throw bad("has a step that is not a number");
        if (step == 0) throw bad("has step 0");
      }
      for (int64_t k = first; k <= last; k += step) frames.push_back(int(k));
    }
    if (comma == text.size()) break;
    begin = comma + 1;
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

std::string formatFrameList(const std::vector<int>& frames) {
  std::string out;
  auto append = [&](const std::string& item) { out += (out.empty() ? "" : ",") + item; };
  for (size_t i = 0; i < frames.size();) {
    size_t j = i;
    if (i + 2 < frames.size()) {
      const int step = frames[i + 1] - frames[i];
      while (j + 1 < frames.size() && frames[j + 1] - frames[j] == step) ++j;
    }
    if (j >= i + 2) {
      const int step = frames[i + 1] - frames[i];
      append(std::to_string(frames[i]) + "-" + std::to_string(frames[j]) + (step == 1 ? "" : "x" + std::to_string(step)));
      i = j + 1;
    } else {
      append(std::to_string(frames[i]));
      ++i;
    }
  }
  return out;
}

}  // namespace geri::cli
