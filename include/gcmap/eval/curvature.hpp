#pragma once
// Discrete Gaussian curvature and the curvature accuracy of a registration (dissertation §6.5.3).
#include <Eigen/Core>

#include "gcmap/mesh/mesh.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap {

/// Gaussian curvature per vertex (#V): angle defect over a third of the incident area. Boundary vertices get
/// 0 (their defect measures the boundary's turning, not the surface).
Eigen::VectorXd gaussian_curvature(const Mesh& mesh, const Topology& topo);

/// d(M1, M2) = (1/n) Σ (g1(v) − g2(f(v)))², with g2 already carried to the source vertices; vertices where
/// either is on a boundary (g == 0 exactly) are left out. Returns 0 for no vertex.
double curvature_accuracy(const Eigen::VectorXd& source_curvature,
                          const Eigen::VectorXd& target_curvature_at_f);

}  // namespace gcmap
