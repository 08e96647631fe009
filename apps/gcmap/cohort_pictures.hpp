#pragma once
// Pictures on a cohort store's template shared by `cohort classify` and `cohort stats`.
#include <string>

#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/mesh/labels.hpp"

namespace gcmap::cli {

/// Per-vertex classes `cls` (#V of the template, its table's colours) drawn on the template in 3D and on its
/// planar (intrinsic) map with the atlas graph; a face takes the class of its most telling corner (classes 1
/// and 2 first, then 3). A template that cannot be mapped gets a warning, not an error (the numbers are
/// written already).
void draw_on_template(const std::string& path, const CohortStore& c, const Labels& cls,
                      const std::string& panel_title, const std::string& title);

}  // namespace gcmap::cli
