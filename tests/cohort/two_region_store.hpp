// A small cohort store for the learning tests: a 6×6 grid, 16 subjects (odd ones patients), thickness lowered
// by 0.4 in patients on the left half (region 1, "left"; "right" is region 2), a "region" attribute, age as a
// covariate.
#pragma once

#include <random>
#include <string>

#include "gcmap/cohort/cohort_store.hpp"
#include "test_support.hpp"

namespace gcmap::test {

inline CohortStore two_region_store() {
  const Mesh grid = planar_grid(6);
  const int V = grid.num_vertices(), S = 16;
  CohortStore c;
  c.template_mesh.V = grid.V;
  c.template_mesh.F = grid.F;
  c.template_labels.ids.resize(V);
  for (int v = 0; v < V; ++v) c.template_labels.ids(v) = grid.V(v, 0) < 0.5 ? 1 : 2;
  c.template_labels.table.entries = {make_label_entry(1, "left"), make_label_entry(2, "right")};
  c.attributes = {"thickness", "region"};
  c.covariates["age"].resize(S);
  c.data.assign(2, Eigen::MatrixXf(S, V));
  std::mt19937_64 rng(5);
  std::normal_distribution<double> N(0, 1);
  for (int s = 0; s < S; ++s) {
    c.subject_ids.push_back("s" + std::to_string(s));
    c.groups.push_back(s % 2 ? "patient" : "control");
    c.covariates["age"][s] = 40 + s;
    for (int v = 0; v < V; ++v) {
      c.data[0](s, v) =
          static_cast<float>(2.5 + 0.2 * N(rng) - (s % 2 && c.template_labels.ids(v) == 1 ? 0.4 : 0.0));
      c.data[1](s, v) = static_cast<float>(c.template_labels.ids(v));
    }
  }
  c.status = Eigen::VectorXi::Ones(S);
  return c;
}

}  // namespace gcmap::test
