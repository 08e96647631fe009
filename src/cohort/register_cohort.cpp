#include "gcmap/cohort/register_cohort.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <future>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "gcmap/cohort/attributes.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/eval/dice.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/mesh/sphere_correspondence.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/register/compare_graphs.hpp"
#include "gcmap/register/label_parts.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_pair.hpp"
#include "gcmap/register/register_surfaces.hpp"
#include "gcmap/render/render_surface.hpp"

namespace fs = std::filesystem;

namespace gcmap {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void add(std::string_view s) {
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    h = (h ^ 0xff) * 1099511628211ull;  // field separator
  }
  std::string hex() const {
    char b[17];
    std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(h));
    return b;
  }
};

const std::string& need(const StudySubject& s, const char* key) {
  auto it = s.files.find(key);
  if (it == s.files.end()) throw IoError(std::string("no ") + key + " file in " + s.dir);
  return it->second;
}

std::string options_string(const CohortRegisterOptions& o) {
  std::string s = std::string("gcmap-cohort-2|") + cohort_method_name(o.method) +
                  "|relax=" + std::to_string(o.relax_range) + "|gifti=" + (o.gifti ? "1" : "0") + "|cut=";
  for (const auto& c : o.cut) s += c + ",";
  if (!o.align.empty()) {  // absent when off, so that earlier stores keep their hash
    s += "|align=";
    for (FeatureKind k : o.align) s += std::string(feature_kind_name(k)) + ",";
  }
  for (const auto& a : cohort_attribute_names()) s += "|" + a;
  return s;
}

// Viridis-like colour ramp through five anchors, t in [0, 1]; NaN grey.
Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> ramp(const Eigen::VectorXd& x, double lo, double hi) {
  static const double a[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  Eigen::Matrix<unsigned char, Eigen::Dynamic, 3> c(x.size(), 3);
  for (int v = 0; v < x.size(); ++v) {
    if (!std::isfinite(x[v])) {
      c.row(v) << 150, 150, 150;
      continue;
    }
    const double t = std::clamp((x[v] - lo) / std::max(hi - lo, 1e-12), 0.0, 1.0) * 4;
    const int i = std::min(3, static_cast<int>(t));
    for (int k = 0; k < 3; ++k)
      c(v, k) = static_cast<unsigned char>(std::lround(a[i][k] + (t - i) * (a[i + 1][k] - a[i][k])));
  }
  return c;
}

// 2nd and 98th percentiles of the finite values.
std::pair<double, double> robust_range(const Eigen::VectorXd& x) {
  std::vector<double> v;
  for (int i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i])) v.push_back(x[i]);
  if (v.empty()) return {0, 1};
  std::sort(v.begin(), v.end());
  return {v[v.size() * 2 / 100], v[std::min(v.size() - 1, v.size() * 98 / 100)]};
}

// An exclusive lock on the output folder for the whole run (flock on the folder itself: nothing is left
// behind).
class FolderLock {
 public:
  explicit FolderLock(const std::string& folder) {
    fd_ = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) throw IoError(folder + ": cannot open the output folder: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw IoError(folder +
                    ": another gcmap cohort run is writing into this folder; wait for it to finish or give "
                    "another -o (two studies in one folder would mix)");
    }
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

void check_cohort_outputs(const Study& study, const std::string& out, const CohortRegisterOptions& o) {
  std::vector<std::string> outputs;
  for (const char* n : {"cohort.h5", "mean_thickness.shape.gii", "sd_thickness.shape.gii",
                        "cohort_thickness.png", "cohort.html"})
    outputs.push_back(out + "/" + n);
  std::vector<std::pair<std::string, std::string>> inputs;  // file, whose
  for (const auto& [k, p] : study.template_subject.files)
    inputs.push_back({p, "template " + study.template_subject.id});
  for (const auto& s : study.subjects) {
    for (const auto& [k, p] : s.files) inputs.push_back({p, "subject " + s.id});
    const std::string dir = out + "/subjects/" + s.id;
    outputs.push_back(subject_result_path(out, s.id));
    outputs.push_back(dir + "/correspondence.gcmcorr");
    if (o.gifti)
      for (const auto& a : cohort_attribute_names()) outputs.push_back(dir + "/" + a + ".shape.gii");
  }
  // By resolved path (links and "..", through weakly_canonical) and, for files that exist, by device and
  // inode (hard links).
  std::error_code ec;
  std::map<std::string, std::string> by_path;
  std::map<std::pair<dev_t, ino_t>, std::string> by_inode;
  for (const auto& op : outputs) {
    by_path[fs::weakly_canonical(fs::absolute(op, ec), ec).string()] = op;
    struct stat st {};
    if (::stat(op.c_str(), &st) == 0) by_inode[{st.st_dev, st.st_ino}] = op;
  }
  for (const auto& [in, whose] : inputs) {
    std::string hit;
    if (auto it = by_path.find(fs::weakly_canonical(fs::absolute(in, ec), ec).string()); it != by_path.end())
      hit = it->second;
    struct stat st {};
    if (hit.empty() && ::stat(in.c_str(), &st) == 0)
      if (auto it = by_inode.find({st.st_dev, st.st_ino}); it != by_inode.end()) hit = it->second;
    if (!hit.empty())
      throw InvalidInputError(hit + ": this output of the cohort run would replace the input " + in +
                              " of the " + whose + "; give another -o");
  }
}

const char* cohort_method_name(CohortMethod m) {
  switch (m) {
    case CohortMethod::Intrinsic:
      return "intrinsic";
    case CohortMethod::Sphere:
      return "sphere";
    case CohortMethod::Disk:
      return "disk";
  }
  return "?";
}

CohortMethod parse_cohort_method(const std::string& n) {
  if (n == "intrinsic") return CohortMethod::Intrinsic;
  if (n == "sphere") return CohortMethod::Sphere;
  if (n == "disk") return CohortMethod::Disk;
  throw InvalidInputError("unknown cohort method '" + n + "' (intrinsic, sphere or disk)");
}

std::string subject_result_path(const std::string& out, const std::string& id) {
  return out + "/subjects/" + id + "/result.h5";
}

CohortTemplate load_template(const StudySubject& s, const CohortRegisterOptions& o) {
  CohortTemplate t;
  t.subject = s;
  try {
    t.input = io::read_surface(need(s, "white"));
    t.labels = io::read_labels(need(s, "labels"), t.input.mesh.num_vertices());
    PrepareOptions po;
    po.cut = o.cut;
    if (o.method != CohortMethod::Sphere) {
      t.prepared = prepare_labeled_surface(t.input.mesh, t.labels, po);
      t.graph = extract_atlas_graph(t.prepared.surface.mesh, Topology(t.prepared.surface.mesh),
                                    t.prepared.surface.face_labels);
    }
    if (auto it = s.files.find("sphere"); it != s.files.end()) {
      t.sphere = io::read_surface(it->second).mesh;
      if (t.sphere->num_vertices() != t.input.mesh.num_vertices())
        throw InvalidInputError(it->second + ": " + std::to_string(t.sphere->num_vertices()) +
                                " vertices, the white surface has " +
                                std::to_string(t.input.mesh.num_vertices()));
    }
    if (o.method == CohortMethod::Sphere) need(s, "sphere.reg");
    Fnv h;
    for (const auto& [k, p] : s.files) {
      if (k == "truth") continue;
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) continue;
      h.add(k), h.add(io::read_file_bytes(p));
    }
    t.hash = h.hex();
  } catch (const std::exception& e) {
    throw IoError("template " + s.id + ": " + e.what());
  }
  return t;
}

std::string subject_hash(const CohortTemplate& t, const StudySubject& s, const CohortRegisterOptions& o) {
  Fnv h;
  h.add(options_string(o));
  h.add(t.hash);
  h.add(s.id);
  for (const auto& [k, p] : s.files) {
    std::error_code ec;
    h.add(k);
    if (fs::is_regular_file(p, ec))
      h.add(io::read_file_bytes(p));
    else
      h.add("(missing)");
  }
  return h.hex();
}

SubjectResult register_subject(const CohortTemplate& t, const StudySubject& s, const CohortRegisterOptions& o,
                               const std::string& out, const std::string& known_hash) {
  const auto t0 = std::chrono::steady_clock::now();
  SubjectResult res;
  res.id = s.id;
  try {
    res.hash = known_hash.empty() ? subject_hash(t, s, o) : known_hash;
    const io::SurfaceFile white = io::read_surface(need(s, "white"));
    const int nv = white.mesh.num_vertices(), ntv = t.input.mesh.num_vertices();
    const Labels labels = io::read_labels(need(s, "labels"), nv);
    // What does not depend on the registration (the subject's attributes and, for a synthetic subject, where
    // its true correspondence puts the template's vertices) runs alongside it when the subject has a second
    // thread.
    struct SideWork {
      Eigen::MatrixXd attrs;
      std::optional<Correspondence> truth;
    };
    auto side_work = [&]() {
      SideWork w;
      // Attributes on the subject, carried onto the template.
      SubjectShape shape;
      shape.white = white.mesh;
      for (const char* k : {"smoothwm", "pial"}) {
        auto it = s.files.find(k);
        if (it == s.files.end()) continue;
        Mesh m = io::read_surface(it->second).mesh;
        if (m.num_vertices() != nv)
          throw InvalidInputError(it->second + ": " + std::to_string(m.num_vertices()) +
                                  " vertices, the white surface has " + std::to_string(nv));
        (std::string(k) == "pial" ? shape.pial : shape.smoothwm) = std::move(m);
      }
      for (const char* k : {"thickness", "area", "area.pial", "area.mid", "curv", "sulc", "volume"}) {
        auto it = s.files.find(k);
        if (it != s.files.end()) shape.files[k] = io::read_values(it->second, nv);
      }
      w.attrs = subject_attributes(shape);
      // The subject's medial wall carries no cortical measure (FreeSurfer writes 0 there): NaN, and each
      // template vertex interpolates over the corners that have a value (weights renormalised), so that the
      // rim of the template's cortex is not pulled towards 0.
      {
        PrepareOptions po;
        po.cut = o.cut;
        const std::set<int> cut = resolve_cut_labels(labels.table, po);
        for (int v = 0; v < nv; ++v)
          if (cut.count(labels.ids[v])) w.attrs.row(v).setConstant(kNaN);
      }
      // Distance to the truth (synthetic subjects of a `synth --cohort` base template): the true image of
      // template vertex v is where the subject's true base parameter equals v's sphere position.
      auto truth = s.files.find("truth");
      if (truth != s.files.end() && t.subject.id == "base" && t.sphere) {
        w.truth =
            sphere_correspondence(*t.sphere, Mesh{io::read_truth(truth->second, nv).sphere, white.mesh.F});
      }
      return w;
    };
    const int threads = o.threads_per_subject > 0
                            ? o.threads_per_subject
                            : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::future<SideWork> side_future;
    if (threads > 1) side_future = std::async(std::launch::async, side_work);
    Correspondence corr;
    double flipped = kNaN, steps = kNaN;
    if (o.method == CohortMethod::Sphere) {
      const Mesh ts = io::read_surface(need(t.subject, "sphere.reg")).mesh,
                 ss = io::read_surface(need(s, "sphere.reg")).mesh;
      if (ts.num_vertices() != ntv)
        throw InvalidInputError(need(t.subject, "sphere.reg") + ": not the template's vertices");
      if (ss.num_vertices() != nv)
        throw InvalidInputError(need(s, "sphere.reg") + ": not the white surface's vertices");
      corr = sphere_correspondence(ts, ss);
    } else {
      PrepareOptions po;
      po.cut = o.cut;
      // The pipeline of 'gcmap register' (register_pair: refinement when needed, both sides relaxed), from
      // the template prepared once; its graph too is extracted once (load_template). Labels in parts are
      // found for this pair as 'gcmap register' finds them; the template is prepared again only when its own
      // labels change.
      LabelParts parts;
      if (o.method != CohortMethod::Disk) {
        LabelPartOptions lo;
        lo.ignore = o.cut.empty() ? PrepareOptions::default_cut_names() : o.cut;
        parts = split_shared_label_parts(t.input.mesh, t.labels, white.mesh, labels, lo);
      }
      const bool template_changed = parts.source_changed(), subject_changed = parts.target_changed();
      PairOptions pair;
      pair.method = o.method == CohortMethod::Disk ? RegistrationMethod::Disk : RegistrationMethod::Intrinsic;
      pair.relax_range = o.method == CohortMethod::Disk ? 0 : o.relax_range;
      pair.align = o.align;
      pair.map.threads = threads;
      pair.source_graph = template_changed ? nullptr : &*t.graph;
      pair.source_name = "the template", pair.target_name = need(s, "labels");
      const PairRegistration pr = register_pair(
          template_changed ? prepare_labeled_surface(t.input.mesh, parts.source, po) : t.prepared,
          prepare_labeled_surface(white.mesh, subject_changed ? parts.target : labels, po), pair);
      const Registration& r = pr.registration;
      steps = pr.refinement
                  ? pr.refinement->contracted_a + pr.refinement->contracted_b + pr.refinement->split_regions
                  : 0;
      flipped = r.h_checks.flipped;
      corr = input_correspondence(r, ntv, white.mesh);
    }
    const SideWork side = side_future.valid() ? side_future.get() : side_work();
    const Eigen::MatrixXd& attrs = side.attrs;
    Eigen::MatrixXd carried = Eigen::MatrixXd::Constant(ntv, attrs.cols(), kNaN);
    for (int v = 0; v < ntv; ++v) {
      if (!corr.is_mapped(v)) continue;
      for (int a = 0; a < attrs.cols(); ++a) {
        double sum = 0, w = 0;
        for (int k = 0; k < 3; ++k) {
          const double x = attrs(corr.corners(v, k), a);
          if (std::isfinite(x)) sum += corr.weights(v, k) * x, w += corr.weights(v, k);
        }
        if (w > 1e-9) carried(v, a) = sum / w;
      }
    }
    // Region: the subject's labels in the template's ids (by name), by the dominant corner.
    Eigen::VectorXi ids(nv);
    for (int v = 0; v < nv; ++v) {
      const LabelEntry* e = labels.table.find(labels.ids[v]);
      const LabelEntry* te = e ? t.labels.table.find(e->name) : nullptr;
      ids[v] = te ? te->id : kUnlabeled;
    }
    const Eigen::VectorXi region = corr.transfer_labels(ids, kUnlabeled);
    const int A = static_cast<int>(cohort_attribute_names().size());
    res.data.resize(ntv, A);
    res.data.leftCols(A - 1) = carried.cast<float>();
    for (int v = 0; v < ntv; ++v)
      res.data(v, A - 1) =
          corr.is_mapped(v) ? static_cast<float>(region[v]) : std::numeric_limits<float>::quiet_NaN();
    // Dice of the template's labels and the carried ones, leaving out the medial wall.
    std::vector<int> ignore{kUnlabeled};
    for (int l : t.prepared.report.cut_labels) ignore.push_back(l);
    if (o.method == CohortMethod::Sphere)
      for (const auto& e : t.labels.table.entries)
        for (const auto& n : PrepareOptions::default_cut_names())
          if (e.name == n) ignore.push_back(e.id);
    const DiceResult d = dice_per_region(t.input.mesh, face_labels_from_vertices(t.input.mesh, t.labels.ids),
                                         face_labels_from_vertices(t.input.mesh, region), ignore);
    double truth_error = kNaN;
    if (side.truth) {
      const Correspondence& tc = *side.truth;
      double sum = 0;
      int n = 0;
      for (int v = 0; v < ntv; ++v) {
        if (!corr.is_mapped(v)) continue;
        Eigen::RowVector3d ours = Eigen::RowVector3d::Zero(), truep = Eigen::RowVector3d::Zero();
        for (int k = 0; k < 3; ++k) {
          ours += corr.weights(v, k) * white.mesh.V.row(corr.corners(v, k));
          truep += tc.weights(v, k) * white.mesh.V.row(tc.corners(v, k));
        }
        sum += (ours - truep).norm(), ++n;
      }
      truth_error = n ? sum / n : kNaN;
    }
    const std::string dir = out + "/subjects/" + s.id;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw IoError(dir + ": cannot create folder: " + ec.message());
    io::write_correspondence(dir + "/correspondence.gcmcorr", corr);
    if (o.gifti)
      for (int a = 0; a < A; ++a)
        io::write_values(dir + "/" + cohort_attribute_names()[a] + ".shape.gii",
                         res.data.col(a).cast<double>(), cohort_attribute_names()[a]);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    res.diagnostics = {flipped, d.overall, steps, seconds, truth_error};
    write_subject_result(subject_result_path(out, s.id), res);
  } catch (const std::exception& e) {
    throw Error(s.id + ": " + e.what());
  }
  return res;
}

int gather_cohort(const Study& study, const CohortTemplate& t, const CohortRegisterOptions& o,
                  const std::string& out, bool check_hash, const std::vector<std::string>& known_hashes) {
  CohortStoreHeader h;
  h.template_name = t.subject.id;
  h.template_mesh = t.input.mesh;
  h.template_labels = t.labels;
  h.attributes = cohort_attribute_names();
  for (const auto& s : study.subjects) {
    h.subject_ids.push_back(s.id), h.groups.push_back(s.group);
    for (const auto& c : study.covariate_names) {
      auto it = s.covariates.find(c);
      h.covariates[c].push_back(it == s.covariates.end() ? kNaN : it->second);
    }
  }
  CohortStoreWriter w(out + "/cohort.h5", h);
  int filled = 0;
  // Per template vertex: the cohort's mean and SD of thickness (Welford; memory independent of the subject
  // count).
  const int V = t.input.mesh.num_vertices(), tcol = 0;
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(V), m2 = Eigen::VectorXd::Zero(V);
  Eigen::VectorXi count = Eigen::VectorXi::Zero(V);
  for (size_t i = 0; i < study.subjects.size(); ++i) {
    const StudySubject& s = study.subjects[i];
    const std::string p = subject_result_path(out, s.id);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    if (check_hash) {
      const std::string want =
          i < known_hashes.size() && !known_hashes[i].empty() ? known_hashes[i] : subject_hash(t, s, o);
      if (subject_result_hash(p) != want) continue;
    }
    SubjectResult r = read_subject_result(p);
    if (r.id != s.id) throw IoError(p + ": holds subject '" + r.id + "', expected '" + s.id + "'");
    w.write_subject(static_cast<int>(i), r);
    ++filled;
    for (int v = 0; v < V; ++v) {
      const double x = r.data(v, tcol);
      if (!std::isfinite(x)) continue;
      const double d = x - mean[v];
      mean[v] += d / ++count[v];
      m2[v] += d * (x - mean[v]);
    }
  }
  w.commit();
  Eigen::VectorXd sd(V);
  for (int v = 0; v < V; ++v) {
    if (count[v] == 0) mean[v] = std::numeric_limits<double>::quiet_NaN();
    sd[v] = count[v] > 1 ? std::sqrt(m2[v] / (count[v] - 1)) : std::numeric_limits<double>::quiet_NaN();
  }
  io::write_values(out + "/mean_thickness.shape.gii", mean, "mean thickness");
  io::write_values(out + "/sd_thickness.shape.gii", sd, "between-subject SD of thickness");
  if (filled > 1) {
    const auto [mlo, mhi] = robust_range(mean);
    const auto [slo, shi] = robust_range(sd);
    const auto cm = ramp(mean, mlo, mhi), cs = ramp(sd, slo, shi);
    char a[96], b[96];
    std::snprintf(a, sizeof a, "mean thickness, %.2f (purple) .. %.2f mm (yellow)", mlo, mhi);
    std::snprintf(b, sizeof b, "between-subject SD, %.2f .. %.2f mm", slo, shi);
    RenderOptions ro;
    ro.width = 1600;
    ro.height = 520;
    ro.draw_boundaries = false;
    ro.title = "cohort of " + std::to_string(filled) + " subjects on the template " + t.subject.id;
    render_surfaces_png(out + "/cohort_thickness.png", {{&t.input.mesh, &cm, a}, {&t.input.mesh, &cs, b}},
                        ro);
  }
  return filled;
}

nlohmann::json cohort_run_report_to_json(const CohortRunReport& r, CohortMethod method) {
  nlohmann::json f = nlohmann::json::array();
  for (const auto& [id, why] : r.failures) f.push_back({{"subject", id}, {"error", why}});
  return {{"store", r.store},       {"method", cohort_method_name(method)},
          {"subjects", r.subjects}, {"done", r.done},
          {"skipped", r.skipped},   {"failed", r.failed},
          {"failures", f},          {"seconds", {{"total", r.seconds}}}};
}

void CohortRegisterOptions::validate() const {
  PairOptions pair;  // the relaxation's range is the pair registration's
  pair.relax_range = relax_range;
  pair.validate();
}

CohortRunReport register_cohort(const Study& study, const CohortRegisterOptions& o0, const std::string& out,
                                int threads,
                                const std::function<void(int, int, const std::string&)>& progress) {
  // The machine's threads are shared among the subjects registered at once.
  o0.validate();
  const int n = std::max(1, std::min<int>(threads, static_cast<int>(study.subjects.size())));
  CohortRegisterOptions o = o0;
  if (o.threads_per_subject <= 0)
    o.threads_per_subject = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / n);
  const auto t0 = std::chrono::steady_clock::now();
  // Everything that can be refused before any file is written: the template (its files, --labels, --hemi),
  // and outputs that would replace inputs.
  const CohortTemplate t = load_template(study.template_subject, o0);
  check_cohort_outputs(study, out, o);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw IoError(out + ": cannot create folder: " + ec.message());
  const FolderLock lock(
      out);  // held until the store is written (a refused run leaves OUT to the run holding it)
  fs::create_directories(out + "/subjects", ec);
  if (ec) throw IoError(out + ": cannot create folder: " + ec.message());
  std::vector<std::string> hashes(study.subjects.size());
  CohortRunReport rep;
  rep.subjects = static_cast<int>(study.subjects.size());
  std::vector<char> ok(study.subjects.size(), 0);
  std::atomic<size_t> next{0};
  std::mutex m;
  int finished = 0;
  auto work = [&] {
    for (size_t i; (i = next++) < study.subjects.size();) {
      const StudySubject& s = study.subjects[i];
      std::string failure;
      bool skipped = false;
      try {
        const std::string p = subject_result_path(out, s.id);
        const std::string h = subject_hash(t, s, o);
        hashes[i] = h;
        if (subject_result_hash(p) == h)
          skipped = true;
        else
          register_subject(t, s, o, out, h);
      } catch (const std::exception& e) {
        failure = e.what();
        std::string msg = failure;
        if (!msg.compare(0, s.id.size() + 2, s.id + ": ")) msg = msg.substr(s.id.size() + 2);
        failure = msg;
        // No half-written subject: a stale result of older inputs goes.
        std::error_code rc;
        fs::remove(subject_result_path(out, s.id), rc);
      }
      std::lock_guard<std::mutex> lock(m);
      ++finished;
      if (!failure.empty())
        ++rep.failed, rep.failures.push_back({s.id, failure});
      else if (skipped)
        ++rep.skipped;
      else
        ++rep.done;
      ok[i] = failure.empty();
      if (progress) progress(finished, rep.subjects, failure.empty() ? "" : s.id + ": " + failure);
    }
  };
  std::vector<std::thread> pool;
  for (int k = 1; k < n; ++k) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  std::sort(rep.failures.begin(), rep.failures.end());
  // Only results of this study's inputs: a row another run left in OUT (another study, older inputs) is not
  // gathered.
  gather_cohort(study, t, o, out, true, hashes);
  rep.store = out + "/cohort.h5";
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

}  // namespace gcmap
