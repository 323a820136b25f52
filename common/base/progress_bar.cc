#include "common/base/progress_bar.h"

#include <algorithm>
#include <string>

namespace bpmcal {

std::string ProgressBar(double fraction, int width) {
  width = std::max(0, width);
  // + 1e-9: a fraction of exactly k / width fills k cells despite rounding (0.3 * 10 -> 2.99...).
  const int filled =
      std::min(width, static_cast<int>(std::clamp(fraction, 0.0, 1.0) * width + 1e-9));
  std::string bar;
  bar.reserve(static_cast<size_t>(width) + 2);
  bar.push_back('[');
  bar.append(static_cast<size_t>(filled), '#');
  bar.append(static_cast<size_t>(width - filled), '-');
  bar.push_back(']');
  return bar;
}

}  // namespace bpmcal
