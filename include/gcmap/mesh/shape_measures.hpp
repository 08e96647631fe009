#pragma once
// Per-vertex shape measures of a surface (METHOD §8, dissertation §5.5.1): principal curvatures by per-vertex
// quadric fitting and what follows from them, the cotangent mean curvature, vertex areas, cortical volume.
// Formulas and their sources: docs/cohort.md. Used by the cohort attributes (cohort/attributes.hpp) and the
// synthetic data (synth/).
#include <Eigen/Core>
#include <vector>

#include "gcmap/mesh/mesh.hpp"

namespace gcmap {

/// Principal curvatures per vertex (#V each), k1 ≥ k2, in 1/length. Sign: FreeSurfer's convention with
/// outward (counter-clockwise) faces — convex places (gyral crowns) are negative, concave (sulcal fundi)
/// positive; a sphere of radius r has k1 = k2 = −1/r.
struct PrincipalCurvatures {
  Eigen::VectorXd k1, k2;
};

/// Quadric fitting: per vertex, the neighbours within two rings in the tangent frame of the area-weighted
/// normal, least-squares fit of z = a x² + b xy + c y² + d x + e y, principal curvatures = eigenvalues of the
/// shape operator of that height function at the vertex. Vertices with fewer than 5 neighbours in the two
/// rings (or a degenerate fit) get NaN. Precondition: F indexes V. Throws InvalidInputError on a face index
/// out of range.
PrincipalCurvatures principal_curvatures(const Mesh& mesh);

/// Mean curvature by the cotangent Laplace–Beltrami operator (the mean-curvature normal ½ΔX over the
/// barycentric vertex area, signed against the vertex normal; same sign convention as above). An independent
/// estimator, used to check the quadric fit and to write synthetic ?h.curv files. Boundary vertices get NaN.
Eigen::VectorXd cotangent_mean_curvature(const Mesh& mesh);

/// A third of the incident face areas (#V): FreeSurfer's ?h.area convention.
Eigen::VectorXd vertex_areas(const Mesh& mesh);

/// Shape measures from principal curvatures (element-wise): H = (k1+k2)/2, K = k1·k2, curvedness
/// √((k1²+k2²)/2), bending energy k1²+k2², folding index |k1|(|k1|−|k2|), sharpness (k1−k2)².
struct CurvatureMeasures {
  Eigen::VectorXd mean, gaussian, curvedness, bending_energy, folding_index, sharpness;
};
CurvatureMeasures curvature_measures(const PrincipalCurvatures& k);

/// Cortical volume per vertex between a white and a pial surface of the same connectivity: the thickness
/// |pial − white| times the mean of the two vertex areas. Throws InvalidInputError when the meshes differ in
/// size.
Eigen::VectorXd vertex_volumes(const Mesh& white, const Mesh& pial);

/// Per vertex, its neighbours within two rings (one ring first, each in ascending order of discovery), in
/// compressed rows: vertex v's are items[start[v] .. start[v+1]). Built once for surfaces that share one
/// connectivity.
struct TwoRings {
  std::vector<int> start, items;
};
/// Throws InvalidInputError on a face index out of range.
TwoRings two_rings(const Mesh& mesh);
/// principal_curvatures with the two-ring neighbourhoods given. Precondition: `rings` = two_rings of mesh.F.
PrincipalCurvatures principal_curvatures(const Mesh& mesh, const TwoRings& rings);

}  // namespace gcmap
