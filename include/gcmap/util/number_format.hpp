#pragma once
// Numbers as text for the writers of every stage (CSV, JSON, meshes): the shortest decimal that reads back
// exactly.
#include <string>

namespace gcmap::util {

/// Shortest decimal text that reads back to exactly `v`.
std::string format_double(double v);

}  // namespace gcmap::util
