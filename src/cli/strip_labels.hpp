#pragma once
// The words on a strip of frames (interpolate, extrapolate, transfer, match): each column
// names its frame's number, as in the frame_NNN.obj files beside it.
#include <string>
#include <vector>

namespace baresa::cli {

// "frame 0 (first)", "frame 1", ..., "frame n-1 (last)" for frames[i] = number; `first` and
// `last` ("" for none) are appended in brackets to the first and last column.
inline std::vector<std::string> frame_labels(const std::vector<int>& numbers, const std::string& first = "",
                                             const std::string& last = "") {
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    std::string l = "frame " + std::to_string(numbers[i]);
    if (i == 0 && !first.empty()) l += " (" + first + ")";
    else if (i + 1 == numbers.size() && !last.empty()) l += " (" + last + ")";
    labels.push_back(l);
  }
  return labels;
}

inline std::vector<int> numbers_upto(int n) {
  std::vector<int> v;
  for (int i = 0; i < n; ++i) v.push_back(i);
  return v;
}

}  // namespace baresa::cli
