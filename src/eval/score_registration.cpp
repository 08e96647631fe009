#include "gcmap/eval/score_registration.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "gcmap/errors.hpp"
#include "gcmap/prepare/face_labels.hpp"

namespace gcmap {
namespace {

// Dice on the source faces between the source's labels and the target's labels carried back through
// target_vertex (target label names looked up in the source table).
DiceResult dice_through(const LabeledSurface& s, const std::vector<int>& target_vertex,
                        const Labels& source_labels, const Labels& target_labels,
                        const std::vector<std::string>& ignore_names) {
  // A target label's source id (the source entry of the same name), looked up once per target id; the source
  // ids that are no region, once per table entry.
  std::map<int, int> source_id_of;
  auto source_id = [&](int target_id) {
    auto [it, fresh] = source_id_of.try_emplace(target_id, kUnlabeled);
    if (fresh)
      if (const LabelEntry* e = source_labels.table.find(target_labels.table.name_of(target_id)))
        it->second = e->id;
    return it->second;
  };
  std::set<int> not_regions{kUnlabeled};
  for (const LabelEntry& e : source_labels.table.entries)
    if (std::find(ignore_names.begin(), ignore_names.end(), e.name) != ignore_names.end())
      not_regions.insert(e.id);
  const int n = s.mesh.num_vertices();
  Eigen::VectorXi src_ids(n), moved(n);
  for (int v = 0; v < n; ++v) {
    src_ids[v] = source_labels.ids[s.input_vertex(v)];
    const int t = target_vertex[v];
    moved[v] = t < 0 ? kUnlabeled : source_id(target_labels.ids[t]);
  }
  Eigen::VectorXi fa = face_labels_from_vertices(s.mesh, src_ids),
                  fb = face_labels_from_vertices(s.mesh, moved);
  // Not regions: left out where the source has them, a miss where the target's label carried back is one.
  auto not_region = [&](int id) { return not_regions.count(id) > 0; };
  constexpr int kNotScored = std::numeric_limits<int>::min();
  for (int f = 0; f < fa.size(); ++f) {
    if (not_region(fa[f]))
      fa[f] = fb[f] = kNotScored;
    else if (not_region(fb[f]))
      fb[f] = kNotScored;
  }
  return dice_per_region(s.mesh, fa, fb, {kNotScored});
}

}  // namespace

CorrespondenceScore score_correspondence(const ScoreReference& ref, const std::vector<int>& target_vertex,
                                         const Eigen::MatrixX3d& position) {
  if (!ref.source || !ref.source_labels || !ref.target_labels)
    throw InvalidInputError("score_correspondence: the source and both label sets are required");
  const LabeledSurface& s = *ref.source;
  const int n = s.mesh.num_vertices();
  if (static_cast<int>(target_vertex.size()) != n || position.rows() != n)
    throw InvalidInputError("score_correspondence: " + std::to_string(target_vertex.size()) +
                            " target vertices and " + std::to_string(position.rows()) + " positions for " +
                            std::to_string(n) + " source vertices");
  const int nt = static_cast<int>(ref.target_labels->ids.size());
  for (int v = 0; v < n; ++v)
    if (target_vertex[v] >= nt)
      throw InvalidInputError("score_correspondence: source vertex " + std::to_string(v) +
                              " lands on target vertex " + std::to_string(target_vertex[v]) + " of " +
                              std::to_string(nt));
  CorrespondenceScore out;
  out.dice = dice_through(s, target_vertex, *ref.source_labels, *ref.target_labels, ref.ignore_names);
  if (ref.held_source && ref.held_target)
    out.held_out = dice_through(s, target_vertex, *ref.held_source, *ref.held_target, ref.ignore_names);
  if (ref.truth) {
    const Eigen::MatrixX3d& truth = *ref.truth;
    const std::vector<char>* near = ref.virtual_vertices;
    for (const bool only_virtual : {false, true}) {
      if (only_virtual && (!near || near->empty())) continue;
      TruthError e;
      double sum = 0;
      for (int v = 0; v < n; ++v) {
        const int i = s.original_vertex(v);
        if (i < 0 || i >= truth.rows()) continue;
        if (only_virtual && (v >= static_cast<int>(near->size()) || !(*near)[v])) continue;
        const double d = (position.row(v) - truth.row(i)).norm();
        sum += d, e.max = std::max(e.max, d), ++e.vertices;
      }
      e.mean = sum / std::max(e.vertices, 1);
      (only_virtual ? out.truth_virtual : out.truth) = e;
    }
  }
  return out;
}

std::vector<int> nearest_target_input_vertices(const LabeledSurface& target, const Correspondence& c) {
  std::vector<int> tv(c.corners.rows(), -1);
  for (int v = 0; v < c.corners.rows(); ++v)
    if (c.is_mapped(v)) tv[v] = target.input_vertex(c.dominant_corner(v));
  return tv;
}

void sample_input_correspondence(const LabeledSurface& source, const Correspondence& c,
                                 const Mesh& target_input, std::vector<int>& target_vertex,
                                 Eigen::MatrixX3d& position) {
  const int n = source.mesh.num_vertices();
  target_vertex.assign(n, -1);
  position.setConstant(n, 3, std::numeric_limits<double>::quiet_NaN());
  for (int v = 0; v < n; ++v) {
    const int i = source.input_vertex(v);
    if (i < 0 || i >= c.source_vertices || !c.is_mapped(i)) continue;
    int k;
    c.weights.row(i).maxCoeff(&k);
    target_vertex[v] = c.corners(i, k);
    Eigen::RowVector3d p = Eigen::RowVector3d::Zero();
    for (int j = 0; j < 3; ++j) p += c.weights(i, j) * target_input.V.row(c.corners(i, j));
    position.row(v) = p;
  }
}

nlohmann::json dice_to_json(const DiceResult& d, const LabelTable& t) {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [l, v] : d.per_region) per[t.name_of(l)] = v;
  return {{"overall", d.overall}, {"mean", d.mean}, {"per_region", per}};
}

nlohmann::json truth_error_to_json(const TruthError& e) {
  return {{"mean", e.mean}, {"max", e.max}, {"vertices", e.vertices}};
}

nlohmann::json score_to_json(const CorrespondenceScore& s, const LabelTable& source_table,
                             const LabelTable* held_table) {
  nlohmann::json j = {{"dice", dice_to_json(s.dice, source_table)}};
  if (s.held_out) j["held_out_dice"] = dice_to_json(*s.held_out, held_table ? *held_table : source_table);
  if (s.truth) j["truth_error"] = truth_error_to_json(*s.truth);
  if (s.truth_virtual) j["truth_error_virtual"] = truth_error_to_json(*s.truth_virtual);
  if (s.flipped_faces) j["flipped_faces"] = *s.flipped_faces;
  return j;
}

}  // namespace gcmap
