#include "gcmap/mesh/label_space.hpp"

#include "gcmap/errors.hpp"

namespace gcmap {

LabelSpace::LabelSpace(const std::vector<const LabelTable*>& tables) : tables_(tables) {
  to_common_.resize(tables.size());
  for (size_t t = 0; t < tables.size(); ++t)
    for (const auto& e : tables[t]->entries) {
      auto [it, fresh] = by_name_.try_emplace(e.name, static_cast<int>(names_.size()));
      if (fresh) names_.push_back(e.name);
      to_common_[t].try_emplace(e.id, it->second);  // the first entry of an id wins, as LabelTable::find
    }
  from_common_.assign(tables.size(), std::vector<int>(names_.size(), kUnlabeled));
  for (size_t t = 0; t < tables.size(); ++t)
    for (size_t c = 0; c < names_.size(); ++c)
      if (const LabelEntry* e = tables[t]->find(names_[c])) from_common_[t][c] = e->id;
}

int LabelSpace::common_of_name(const std::string& n) const {
  auto it = by_name_.find(n);
  return it == by_name_.end() ? -1 : it->second;
}

int LabelSpace::to_common(int table, int id) const {
  const auto& m = to_common_.at(table);
  auto it = m.find(id);
  return it != m.end() ? it->second : common_of_name(tables_[table]->name_of(id));
}

int LabelSpace::from_common(int table, int common) const {
  return common < 0 ? kUnlabeled : from_common_.at(table).at(common);
}

Eigen::VectorXi LabelSpace::translate(int from, int to, const Eigen::VectorXi& ids) const {
  if (from < 0 || to < 0 || from >= num_tables() || to >= num_tables())
    throw InvalidInputError("LabelSpace::translate: table index out of range");
  Eigen::VectorXi out(ids.size());
  std::unordered_map<int, int> memo;
  for (Eigen::Index i = 0; i < ids.size(); ++i) {
    auto [it, fresh] = memo.try_emplace(ids[i], 0);
    if (fresh) it->second = from_common(to, to_common(from, ids[i]));
    out[i] = it->second;
  }
  return out;
}

}  // namespace gcmap
