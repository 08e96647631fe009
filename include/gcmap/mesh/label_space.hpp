#pragma once
// One label space for a set of surfaces: every name that occurs in any of their tables gets one common id,
// once, so that comparing, transferring and scoring labels between the surfaces is an array lookup instead of
// a string match on every call (a cohort of N subjects and a template share one LabelSpace).
#include <Eigen/Core>
#include <string>
#include <unordered_map>
#include <vector>

#include "gcmap/mesh/labels.hpp"

namespace gcmap {

class LabelSpace {
 public:
  /// Names are matched exactly (LabelTable::find). An id that a table does not list is known by
  /// LabelTable::name_of's "label_<id>", as everywhere else.
  explicit LabelSpace(const std::vector<const LabelTable*>& tables);

  int num_tables() const { return static_cast<int>(tables_.size()); }
  int size() const { return static_cast<int>(names_.size()); }
  const std::string& name(int common) const { return names_.at(common); }
  /// Common id of label `id` of table `table` (by LabelTable::name_of); -1 when no table has that name.
  int to_common(int table, int id) const;
  /// Id in table `table` of common label `common`; kUnlabeled when that table has no label of this name.
  int from_common(int table, int common) const;
  /// Label ids of table `from` rewritten as ids of table `to` (by name; kUnlabeled where `to` has no such
  /// label).
  Eigen::VectorXi translate(int from, int to, const Eigen::VectorXi& ids) const;

 private:
  int common_of_name(const std::string& n) const;
  std::vector<const LabelTable*> tables_;
  std::vector<std::string> names_;
  std::unordered_map<std::string, int> by_name_;
  std::vector<std::unordered_map<int, int>> to_common_;  ///< per table: listed id -> common id
  std::vector<std::vector<int>> from_common_;            ///< per table: common id -> listed id or kUnlabeled
};

}  // namespace gcmap
