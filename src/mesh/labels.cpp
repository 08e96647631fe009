#include "gcmap/mesh/labels.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace gcmap {

const LabelEntry* LabelTable::find(int id) const {
  for (const auto& e : entries)
    if (e.id == id) return &e;
  return nullptr;
}

const LabelEntry* LabelTable::find(const std::string& name) const {
  for (const auto& e : entries)
    if (e.name == name) return &e;
  return nullptr;
}

std::string LabelTable::name_of(int id) const {
  if (const auto* e = find(id)) return e->name;
  if (id == kUnlabeled) return "unlabeled";
  return "label_" + std::to_string(id);
}

LabelEntry make_label_entry(int id, std::string name) {
  LabelEntry e;
  e.id = id;
  e.name = std::move(name);
  const double h = std::fmod(0.137 + 0.618033988749895 * (id + 1), 1.0) * 6.0;
  const double s = 0.55 + 0.3 * ((id * 7) % 3) / 2.0, val = 0.92 - 0.2 * ((id * 5) % 2);
  const double c = val * s, x = c * (1 - std::fabs(std::fmod(h, 2.0) - 1)), m = val - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  e.r = static_cast<std::uint8_t>(std::lround(255 * (r + m)));
  e.g = static_cast<std::uint8_t>(std::lround(255 * (g + m)));
  e.b = static_cast<std::uint8_t>(std::lround(255 * (b + m)));
  e.a = 255;
  return e;
}

void complete_label_table(Labels& labels) {
  std::set<int> used(labels.ids.data(), labels.ids.data() + labels.ids.size());
  for (int id : used)
    if (id != kUnlabeled && !labels.table.find(id))
      labels.table.entries.push_back(make_label_entry(id, "label_" + std::to_string(id)));
}

}  // namespace gcmap
