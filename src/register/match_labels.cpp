#include "gcmap/register/match_labels.hpp"

#include <algorithm>
#include <cctype>
#include <map>
#include <set>
#include <sstream>

#include "gcmap/errors.hpp"
#include "gcmap/io/read_file.hpp"

namespace gcmap {
namespace {

std::vector<int> used_ids(const Labels& l) {
  std::set<int> s;
  for (int i = 0; i < l.ids.size(); ++i)
    if (l.ids[i] != kUnlabeled) s.insert(l.ids[i]);
  return {s.begin(), s.end()};
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  std::string t = s.substr(b, e - b);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
  return t;
}

}  // namespace

int LabelMatch::renamed() const {
  return static_cast<int>(std::count_if(pairs.begin(), pairs.end(),
                                        [](const LabelPair& p) { return p.source_name != p.target_name; }));
}

std::string normalize_label_name(const std::string& name) {
  static const std::set<std::string> drop{"l", "r", "lh", "rh", "left", "right", "ctx", "roi"};
  std::vector<std::string> tokens;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty() && !drop.count(cur)) tokens.push_back(cur);
    cur.clear();
  };
  for (char c : lower(name)) {
    if (c == '.' || c == '_' || c == '-' || c == ' ')
      flush();
    else
      cur += c;
  }
  flush();
  std::string out;
  for (const std::string& t : tokens) out += (out.empty() ? "" : "_") + t;
  return out.empty() ? lower(name) : out;  // a name made only of dropped tokens stays itself
}

LabelMatch match_labels(const Labels& source, const Labels& target, const LabelMatchOptions& o) {
  LabelMatch m;
  const std::vector<int> us = used_ids(source), ut = used_ids(target);
  std::set<std::string> ignore;
  for (const std::string& n : o.ignore) ignore.insert(lower(n)), ignore.insert(normalize_label_name(n));
  auto ignored = [&](const std::string& n) {
    return ignore.count(lower(n)) || ignore.count(normalize_label_name(n));
  };
  std::map<int, int> s2t, t2s;
  auto add = [&](int s, int t, const char* how) {
    if (s2t.count(s) || t2s.count(t)) return;
    s2t[s] = t, t2s[t] = s;
    m.pairs.push_back({s, t, source.table.name_of(s), target.table.name_of(t), how});
  };
  // 1. The explicit map.
  std::map<std::string, int> sname, tname;
  for (int s : us) sname.emplace(source.table.name_of(s), s);
  for (int t : ut) tname.emplace(target.table.name_of(t), t);
  for (const auto& [a, b] : o.map) {
    const auto is = sname.find(a), it = tname.find(b);
    if (is == sname.end())
      throw InvalidInputError("label map: source label '" + a + "' is not used by the source labels");
    if (it == tname.end())
      throw InvalidInputError("label map: target label '" + b + "' is not used by the target labels");
    add(is->second, it->second, "map");
  }
  if (o.mode == LabelMatchMode::Key) {
    // 2'. Equal ids (two versions of one parcellation).
    const std::set<int> tset(ut.begin(), ut.end());
    for (int s : us)
      if (tset.count(s) && !ignored(source.table.name_of(s)) && !ignored(target.table.name_of(s)))
        add(s, s, "key");
  } else {
    // 2. Exact names.
    for (const auto& [n, s] : sname)
      if (tname.count(n) && !ignored(n)) add(s, tname[n], "name");
    // 3. Normalised names, where the normalised name is unique in both tables.
    if (o.normalize) {
      std::map<std::string, std::vector<int>> ns, nt;
      for (int s : us) ns[normalize_label_name(source.table.name_of(s))].push_back(s);
      for (int t : ut) nt[normalize_label_name(target.table.name_of(t))].push_back(t);
      for (const auto& [k, ss] : ns) {
        const auto it = nt.find(k);
        if (it == nt.end()) continue;
        if (ss.size() != 1 || it->second.size() != 1) {
          for (int s : ss)
            if (!s2t.count(s)) m.ambiguous.push_back(source.table.name_of(s));
          for (int t : it->second)
            if (!t2s.count(t)) m.ambiguous.push_back(target.table.name_of(t));
          continue;
        }
        if (!ignored(source.table.name_of(ss[0]))) add(ss[0], it->second[0], "normalised");
      }
    }
  }
  for (int s : us)
    if (!s2t.count(s) && !ignored(source.table.name_of(s))) m.only_source.push_back(source.table.name_of(s));
  for (int t : ut)
    if (!t2s.count(t) && !ignored(target.table.name_of(t))) m.only_target.push_back(target.table.name_of(t));
  return m;
}

void apply_label_match(const LabelMatch& m, LabelTable& target) {
  std::map<int, std::string> rename;
  std::set<std::string> taken;
  for (const LabelPair& p : m.pairs) rename[p.target_id] = p.source_name, taken.insert(p.source_name);
  for (LabelEntry& e : target.entries) {
    const auto it = rename.find(e.id);
    if (it != rename.end())
      e.name = it->second;
    else if (taken.count(e.name))
      e.name += " (target)";
  }
}

std::vector<std::pair<std::string, std::string>> read_label_map(const std::string& path) {
  const std::string bytes = io::read_file_bytes(path);
  std::istringstream in(bytes);
  std::string line;
  std::vector<std::pair<std::string, std::string>> out;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    std::string a, b;
    const size_t comma = t.find(',');
    if (comma != std::string::npos) {
      a = trim(t.substr(0, comma)), b = trim(t.substr(comma + 1));
      if (b.find(',') != std::string::npos)
        throw IoError(path + ":" + std::to_string(n) + ": expected two columns (source,target)");
    } else {
      std::istringstream w(t);
      std::string extra;
      w >> a >> b >> extra;
      if (!extra.empty())
        throw IoError(path + ":" + std::to_string(n) + ": expected two columns (source,target)");
    }
    if (a.empty() || b.empty())
      throw IoError(path + ":" + std::to_string(n) + ": expected two columns (source,target)");
    if (out.empty() && lower(a) == "source" && lower(b) == "target") continue;
    out.emplace_back(a, b);
  }
  if (out.empty()) throw IoError(path + ": no label pairs");
  return out;
}

std::string label_match_table(const LabelMatch& m) {
  std::ostringstream o;
  const int same = static_cast<int>(m.pairs.size()) - m.renamed();
  o << "label matching: " << m.pairs.size() << " regions matched (" << same << " by the same name, "
    << m.renamed() << " renamed), " << m.only_source.size() << " only in the source, " << m.only_target.size()
    << " only in the target\n";
  if (m.renamed() > 0) {
    size_t w = 6;
    for (const LabelPair& p : m.pairs) w = std::max(w, p.source_name.size());
    o << "  " << std::string("source") << std::string(w - 6 + 2, ' ') << "target  (rule)\n";
    for (const LabelPair& p : m.pairs)
      if (p.source_name != p.target_name)
        o << "  " << p.source_name << std::string(w - p.source_name.size() + 2, ' ') << p.target_name << "  ("
          << p.how << ")\n";
  }
  for (const std::string& n : m.only_source) o << "  only in the source: " << n << "\n";
  for (const std::string& n : m.only_target) o << "  only in the target: " << n << "\n";
  for (const std::string& n : m.ambiguous) o << "  ambiguous normalised name: " << n << "\n";
  return o.str();
}

}  // namespace gcmap
