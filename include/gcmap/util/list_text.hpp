#pragma once
// A long list of names in a message or a summary: the first few, then how many more.
#include <string>
#include <vector>

namespace gcmap::util {

/// Up to `n` of `names` joined by ", ", followed by " and K more" when K were left out.
inline std::string list_some(const std::vector<std::string>& names, size_t n) {
  std::string out;
  for (size_t i = 0; i < names.size() && i < n; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > n) out += " and " + std::to_string(names.size() - n) + " more";
  return out;
}

}  // namespace gcmap::util
