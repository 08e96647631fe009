#pragma once
// The two pictures of a registration: the source carried into the target's planar domain next to the target's
// map (dissertation Fig. 4.8), and a checkerboard drawn on the source, carried onto the target (Fig. 4.9).
#include <string>
#include <vector>

#include "gcmap/register/register_surfaces.hpp"

namespace gcmap {

/// Panels: the source in the target domain (h) and the target's map with its straight-line graph; when
/// `merged_regions` names regions the refinement merged, a third panel shows them in colour and every other
/// region pale. Returns PNG bytes. Throws InvalidInputError, IoError as render_map_figure_png.
std::string registration_figure_png(const Registration& r, const std::vector<std::string>& merged_regions,
                                    const std::string& title);

/// Three 3D panels: the source's atlas with a checkerboard of the target domain laid over it, the deformed
/// source (the checkerboard on the target surface), and the target's atlas. Returns PNG bytes.
std::string carried_figure_png(const Registration& r, const std::string& title);

}  // namespace gcmap
