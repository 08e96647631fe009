#pragma once
// The pictures and the page of one map beyond its own figure (`gcmap map --figure`, `--html`): the
// side-by-side comparison of the 3D surface with its disk, uniform and intrinsic maps (Fig. 3.1 / 4.1), and
// the HTML page with the 3D surface, its atlas and area distortion, the map with region names on hover and
// the report.
#include <nlohmann/json.hpp>
#include <string>

#include "gcmap/map/map_surface.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/prepare/prepare.hpp"

namespace gcmap {

/// The four-panel figure (.png, .svg or .pdf by extension): `input` with `input_labels` in 3D, the
/// unconstrained disk map, the uniform and the intrinsic map of `prepared` (`sm`, a map by `method`, is
/// reused for its own panel). `name` titles it. Throws IoError.
void render_map_comparison_figure(const std::string& path, const PreparedSurface& prepared,
                                  const SurfaceMap& sm, MapMethod method, const Mesh& input,
                                  const Labels& input_labels, const std::string& name);

/// The map's page, written atomically: the prepared surface with `vertex_labels` and the per-vertex log area
/// ratio (planar / 3D), the map with region names on hover, and `report`'s map, graph and prepare tables.
void write_map_page(const std::string& path, const SurfaceMap& sm, MapMethod method,
                    const Labels& vertex_labels, const nlohmann::json& report, const std::string& name);

}  // namespace gcmap
