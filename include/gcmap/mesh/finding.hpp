#pragma once
// One thing a stage found (validation, preparation, refinement): a key, a count, whether it changed the
// surface, its numbers as named fields and a sentence for people. Shared by every stage, so it lives in
// mesh/.
#include <string>
#include <utility>
#include <vector>

namespace gcmap {

/// `repaired` tells whether the mesh was changed because of it. `values`: the finding's numbers by name (e.g.
/// {"area_fraction", 0.0123}), the same ones the message prints, for programs to read instead of parsing
/// `message`.
struct Finding {
  std::string kind;  ///< short key, e.g. "duplicate_faces"
  long count = 0;
  bool repaired = false;
  std::string message;
  std::vector<std::pair<std::string, double>> values = {};

  /// The value named `name`, or `fallback` when the finding has none.
  double value(const std::string& name, double fallback = 0) const {
    for (const auto& [k, v] : values)
      if (k == name) return v;
    return fallback;
  }
};

}  // namespace gcmap
