#pragma once
// Moved: split_edges is a mesh operation used by prepare/, graph/ and register/ alike, and lives in mesh/. Kept for
// code that still includes the old path; include "gcmap/mesh/split_edges.hpp" instead.
#include "gcmap/mesh/split_edges.hpp"
