#pragma once
// Internal to the refinement: Case 2 (dissertation §4.4.1), two-edged regions split alike in every surface.
#include <string>
#include <vector>

#include "refine_common.hpp"

namespace gcmap::refine_detail {

// Case 2 over surfaces whose graphs are consistent: each two-edged region of the first is split the same way
// (same key) in all of them, or in none. Returns the number split; names left unsplit go to `left`.
int split_two_edged(std::vector<SurfaceState>& st, int max_node_regions, const std::string& who,
                    std::vector<std::string>& actions, std::vector<std::string>& left);

}  // namespace gcmap::refine_detail
