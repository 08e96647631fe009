#pragma once
// The HTML page of a cohort registration (`gcmap cohort register --html`): the template surface in its atlas
// colours with the mean over the registered subjects of a few attributes as overlays, and the per-subject
// diagnostics table.
#include <string>

#include "gcmap/cohort/study.hpp"

namespace gcmap {

/// Reads the template's white surface and labels and every subject's OUT/subjects/<id>/result.h5 that exists
/// (one at a time), and writes the page atomically. `method` is shown in the summary. Subjects without a
/// result are listed as missing. Throws IoError naming a file that cannot be read.
void write_cohort_page(const std::string& path, const Study& study, const std::string& out,
                       const std::string& method);

}  // namespace gcmap
