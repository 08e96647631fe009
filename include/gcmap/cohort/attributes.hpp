#pragma once
// Per-vertex shape attributes of one subject (METHOD §8, dissertation §5.5.1): the fixed attribute list of
// the cohort store and the table of them for one subject, from its surfaces, its FreeSurfer files and the
// shape measures of mesh/shape_measures.hpp. Formulas and their sources: docs/cohort.md.
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/shape_measures.hpp"

namespace gcmap {

/// The 17 attributes of the cohort store, in order (the last is the region).
const std::vector<std::string>& cohort_attribute_names();

/// What one subject has: its white surface, optional smoothwm and pial (same vertices), and the FreeSurfer
/// per-vertex files found (key: thickness, area, area.pial, area.mid, curv, sulc, volume; #V each).
struct SubjectShape {
  Mesh white;
  std::optional<Mesh> smoothwm, pial;
  std::map<std::string, Eigen::VectorXd> files;
};

/// #V × 16: every attribute of cohort_attribute_names() but the region, NaN where the subject lacks what it
/// needs. Read files win over computed values (thickness from white+pial when no file, area = vertex area of
/// white, etc.; the table in docs/cohort.md). Curvatures are measured on smoothwm when present, else on
/// white.
Eigen::MatrixXd subject_attributes(const SubjectShape& s);

}  // namespace gcmap
