#pragma once
// The HTML page of a registration (`gcmap register --html`): both input surfaces in their atlas colours, the
// target's labels carried onto the source, the area distortion and the flipped faces of h as overlays, the
// three planar maps (source φ1, source in the target's domain h, target φ2) side by side, and the report with
// its comparison table.
#include <nlohmann/json.hpp>
#include <string>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/register/register_surfaces.hpp"

namespace gcmap {

/// Per prepared source vertex: the mean over its faces of log((area share on the target) / (area share on the
/// source)), from r.deformed (#V_prepared).
Eigen::VectorXd registration_log_area_ratio(const Registration& r);
/// Per prepared source vertex: 1 when one of its faces is flipped in h (signed area against the majority),
/// else 0.
Eigen::VectorXd registration_flipped_vertices(const Registration& r);

/// Writes the page atomically (write_html_page). `source` / `target` are the input surfaces with their input
/// labels (the target's table as matched to the source's names); `report` is what report.json holds. Throws
/// IoError, and InvalidInputError when the labels do not fit the surfaces.
void write_register_page(const std::string& path, const std::string& title, const Registration& r,
                         const Mesh& source, const Labels& source_labels, const Mesh& target,
                         const Labels& target_labels, const nlohmann::json& report);

}  // namespace gcmap
