#pragma once
// Moved: LabeledSurface is a shared type and lives in mesh/ (every stage sees it). Kept for code that still
// includes the old path; include "gcmap/mesh/labeled_surface.hpp" instead.
#include "gcmap/mesh/labeled_surface.hpp"
