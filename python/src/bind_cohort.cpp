// gcmap._gcmap: cohorts (as gcmap cohort register) and their stores and group maps (as gcmap cohort stats).
#include "bindings.hpp"
#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/register_cohort.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/register/align_features.hpp"

namespace gcmap::python {
void bind_cohort(py::module_& m) {
  m.def(
      "register_cohort",
      [](py::object study_arg, py::object out_arg, const std::string& method, int jobs, int threads,
         const std::string& template_id, const std::string& hemi, const std::string& labels,
         const std::string& subjects_dir, const std::vector<std::string>& subjects,
         const std::vector<std::string>& cut, int relax_range, bool gifti, py::object progress,
         const std::string& align) {
        const auto study_path = path_of(study_arg), out = path_of(out_arg);
        if (!study_path)
          throw InvalidInputError(
              "study: expected a path (participants table, synth folder or SUBJECTS_DIR)");
        if (!out) throw InvalidInputError("out_dir: expected a path");
        if (jobs < 1 || jobs > 256) throw InvalidInputError("jobs: must be between 1 and 256");
        if (threads < 0) throw InvalidInputError("threads: must be ≥ 0");
        StudyOptions so;
        so.template_id = template_id, so.hemi = hemi, so.labels = labels, so.subjects_dir = subjects_dir;
        so.subject_list = subjects;
        CohortRegisterOptions ro;
        ro.method = parse_cohort_method(method);
        ro.cut = cut, ro.relax_range = relax_range, ro.gifti = gifti, ro.threads_per_subject = threads;
        ro.align = parse_feature_kinds(align);
        // The callback runs on the library's worker threads: it takes the GIL; what it raises is raised after
        // the run (the registrations are not interrupted).
        std::exception_ptr callback_error;
        std::function<void(int, int, const std::string&)> cb;
        if (!progress.is_none())
          cb = [&](int done, int total, const std::string& failure) {
            py::gil_scoped_acquire acquire;
            if (callback_error) return;
            try {
              progress(done, total, failure.empty() ? py::object(py::none()) : py::object(py::str(failure)));
            } catch (...) {
              callback_error = std::current_exception();
            }
          };
        CohortRunReport r;
        {
          py::gil_scoped_release release;
          const Study study = load_study(*study_path, so);
          r = register_cohort(study, ro, *out, jobs, cb);
        }
        if (callback_error) std::rethrow_exception(callback_error);
        return to_python(cohort_run_report_to_json(r, ro.method));
      },
      py::arg("study"), py::arg("out_dir"), py::kw_only(), py::arg("method") = "intrinsic",
      py::arg("jobs") = 1, py::arg("threads") = 0, py::arg("template") = "", py::arg("hemi") = "lh",
      py::arg("labels") = "aparc", py::arg("subjects_dir") = "",
      py::arg("subjects") = std::vector<std::string>{}, py::arg("cut") = std::vector<std::string>{},
      py::arg("relax_range") = 2, py::arg("gifti") = true, py::arg("progress") = py::none(),
      py::arg("align") = "none",
      "As 'gcmap cohort register': the template registered onto every subject (jobs at once, threads each; "
      "0: the "
      "hardware threads shared), resumable, then OUT/cohort.h5. Returns the run report (store, method, "
      "subjects, done, "
      "skipped, failed, failures [{subject, error}], seconds). progress(done, total, failure_or_None) is "
      "called after "
      "each subject.");
  m.def(
      "read_cohort",
      [](py::object path_arg) {
        const auto path = path_of(path_arg);
        if (!path) throw InvalidInputError("store: expected a path to cohort.h5");
        // The GIL stays held; the reader serialises its HDF5 calls with the store's own lock (libhdf5 is not
        // built thread-safe).
        CohortStore c = read_cohort_store(*path);
        py::dict t, data, cov, diag;
        t["name"] = c.template_name;
        t["vertices"] = py::cast(Eigen::MatrixXd(c.template_mesh.V));
        t["faces"] = py::cast(Eigen::MatrixX3i(c.template_mesh.F));
        t["labels"] = py::cast(std::move(c.template_labels.ids));
        std::vector<int> label_ids;
        std::vector<std::string> label_names;
        for (const LabelEntry& e : c.template_labels.table.entries)
          label_ids.push_back(e.id), label_names.push_back(e.name);
        t["label_ids"] = label_ids;
        t["label_names"] = label_names;
        for (size_t a = 0; a < c.attributes.size(); ++a)
          data[py::str(c.attributes[a])] = py::cast(std::move(c.data[a]));
        auto column = [](const std::vector<double>& v) {
          return py::cast(Eigen::VectorXd(
              Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()))));
        };
        for (const auto& [name, values] : c.covariates) cov[py::str(name)] = column(values);
        for (const auto& [name, values] : c.diagnostics) diag[py::str(name)] = column(values);
        py::dict out;
        out["template"] = t;
        out["attributes"] = c.attributes;
        out["subjects"] = c.subject_ids;
        out["groups"] = c.groups;
        out["status"] = py::cast(std::move(c.status));
        out["covariates"] = cov;
        out["diagnostics"] = diag;
        out["data"] = data;
        return out;
      },
      py::arg("store"),
      "Reads a cohort store (cohort.h5) as a dict: template {name, vertices (V, 3), faces (F, 3), labels "
      "(V,), "
      "label_ids, label_names}, attributes, subjects, groups, status (S,), covariates {name: (S,)}, "
      "diagnostics "
      "{name: (S,)}, data {attribute: float32 (S, V), NaN where a template vertex has no image}.");
  m.def(
      "group_maps",
      [](const Eigen::MatrixXd& Y, const Eigen::VectorXi& group, std::optional<Eigen::MatrixXd> covariates,
         std::optional<Eigen::MatrixX3i> faces, int permutations, std::uint64_t seed, int threads) {
        const Eigen::MatrixXd C = covariates ? *covariates : Eigen::MatrixXd(Y.rows(), 0);
        learn::GroupMapOptions o;
        o.permutations = permutations, o.seed = seed, o.threads = threads;
        o.tfce = faces.has_value();
        if (threads < 1) throw InvalidInputError("group maps: threads must be ≥ 1");
        learn::GroupMaps g;
        {
          py::gil_scoped_release release;
          std::vector<std::pair<int, int>> edges;
          if (faces) {
            for (Eigen::Index f = 0; f < faces->rows(); ++f)
              for (int k = 0; k < 3; ++k)
                if ((*faces)(f, k) < 0 || (*faces)(f, k) >= Y.cols())
                  throw InvalidInputError("faces: row " + std::to_string(f) + " names vertex " +
                                          std::to_string((*faces)(f, k)) + ", but Y has " +
                                          std::to_string(Y.cols()) + " columns");
            edges = learn::mesh_edges(*faces, static_cast<int>(Y.cols()));
          }
          g = learn::group_maps(Y, group, C, edges, o);
        }
        py::dict out;
        out["d"] = py::cast(std::move(g.d));
        out["t"] = py::cast(std::move(g.t));
        out["p"] = py::cast(std::move(g.p));
        out["q_fdr"] = py::cast(std::move(g.q_fdr));
        out["p_max_t"] = py::cast(std::move(g.p_max_t));
        if (o.tfce) out["tfce"] = py::cast(std::move(g.tfce)), out["p_tfce"] = py::cast(std::move(g.p_tfce));
        out["dof"] = g.dof;
        out["permutations"] = g.permutations;
        return out;
      },
      py::arg("Y"), py::arg("group"), py::arg("covariates") = py::none(), py::kw_only(),
      py::arg("faces") = py::none(), py::arg("permutations") = 1000, py::arg("seed") = 1,
      py::arg("threads") = 1,
      "Vertex-wise group maps as 'gcmap cohort stats': Y (S, V), group (S,) in {0, 1}, covariates (S, C) or "
      "None. "
      "Returns d (Cohen's d), t and p (the group coefficient of the linear model with the covariates), "
      "q_fdr, "
      "p_max_t (permutation family-wise), and with faces (F, 3) of the template also tfce and p_tfce; dof.");
}
}  // namespace gcmap::python
