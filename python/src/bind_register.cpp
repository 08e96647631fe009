// gcmap._gcmap: the registration of two surfaces through their atlas graphs (as gcmap register).
#include "bindings.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/register/register_pair.hpp"
#include "gcmap/register/registration_report.hpp"

namespace gcmap::python {
namespace {

struct RegisterResult {
  Correspondence correspondence;
  Eigen::MatrixX3d deformed;  // prepared source vertices on the target surface
  Eigen::MatrixX3i source_faces;
  json report;
};

RegisterResult result_of(const PairRegistration& p, int source_input_vertices, const Mesh& target_input,
                         json report) {
  const Registration& r = p.registration;
  RegisterResult out;
  out.correspondence = input_correspondence(r, source_input_vertices, target_input);
  out.deformed = r.deformed;
  out.source_faces = r.source.surface.mesh.F;
  out.report = std::move(report);
  return out;
}

PairOptions pair_options(const std::string& method, int relax_range, const std::string& align) {
  PairOptions o;
  o.method = parse_registration_method(method);
  o.relax_range = relax_range;
  o.align = parse_feature_kinds(align);
  o.keep_unrelaxed = true;  // scored in the report, as the CLI does
  o.validate();
  return o;
}

// What 'gcmap register' runs (register_pair): refinement when the graphs differ, then registration with both
// maps relaxing their virtual curves.
RegisterResult register_prepared(const Prepared& src, const Prepared& tgt, const std::string& method,
                                 int relax_range, const std::string& align) {
  const PairOptions o = pair_options(method, relax_range, align);
  const PairRegistration p = register_pair(src.prepared, tgt.prepared, o);
  return result_of(p, src.input.num_vertices(), tgt.input,
                   registration_report(p, o, {}, src.labels, tgt.labels, tgt.input));
}

// 'gcmap register' from arrays (register_inputs): the target's label names matched to the source's (exact,
// then normalised: L_/lh./_ROI/case), both prepared, then registered.
RegisterResult register_arrays(const Eigen::MatrixX3d& sv, const Eigen::MatrixX3i& sf, const Labels& sl,
                               const Eigen::MatrixX3d& tv, const Eigen::MatrixX3i& tf, const Labels& tl,
                               const std::vector<std::string>& cut, const std::string& method,
                               int relax_range, const std::string& align) {
  for (const auto& [labels, rows, what] :
       {std::tuple{&sl, sv.rows(), "source_labels"}, std::tuple{&tl, tv.rows(), "target_labels"}})
    if (labels->ids.size() != rows)
      throw InvalidInputError(std::string(what) + ": " + std::to_string(labels->ids.size()) +
                              " entries for " + std::to_string(rows) + " vertices");
  InputPairOptions po;
  po.pair = pair_options(method, relax_range, align);
  po.prepare.cut = cut;
  const Mesh a = make_mesh(sv, sf), b = make_mesh(tv, tf);
  const InputPairRegistration p = register_inputs(a, sl, b, tl, po);
  return result_of(p, a.num_vertices(), b, registration_report(p, po, sl, b));
}

}  // namespace

void bind_register(py::module_& m) {
  py::class_<RegisterResult>(m, "Registration", "A registration of a source onto a target surface.")
      .def_readonly("correspondence", &RegisterResult::correspondence)
      .def_readonly("deformed", &RegisterResult::deformed,
                    "prepared source vertices placed on the target (#V'×3)")
      .def_readonly("source_faces", &RegisterResult::source_faces)
      .def_property_readonly("report", [](const RegisterResult& r) { return to_python(r.report); });
  m.def(
      "register_prepared",
      [](const Prepared& s, const Prepared& t, const std::string& method, int relax_range,
         const std::string& align) {
        py::gil_scoped_release release;
        return register_prepared(s, t, method, relax_range, align);
      },
      py::arg("source"), py::arg("target"), py::arg("method") = "intrinsic", py::arg("relax_range") = 2,
      py::arg("align") = "none",
      "Registers two prepared surfaces through their atlas graphs (refined when they differ); label names as "
      "given.");
  m.def(
      "register_arrays",
      [](const Eigen::MatrixX3d& sv, const Eigen::MatrixX3i& sf, const Labels& sl, const Eigen::MatrixX3d& tv,
         const Eigen::MatrixX3i& tf, const Labels& tl, const std::vector<std::string>& cut,
         const std::string& method, int relax_range, const std::string& align) {
        py::gil_scoped_release release;
        return register_arrays(sv, sf, sl, tv, tf, tl, cut, method, relax_range, align);
      },
      py::arg("source_vertices"), py::arg("source_faces"), py::arg("source_labels"),
      py::arg("target_vertices"), py::arg("target_faces"), py::arg("target_labels"),
      py::arg("cut") = std::vector<std::string>{}, py::arg("method") = "intrinsic",
      py::arg("relax_range") = 2, py::arg("align") = "none",
      "As 'gcmap register': target label names matched to the source's, both prepared, refined, registered.");
}
}  // namespace gcmap::python
