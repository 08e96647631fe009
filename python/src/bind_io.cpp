// gcmap._gcmap: labels, surfaces, values, landmarks and correspondences, read and written as the CLI does.
#include "bindings.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/mesh/correspondence.hpp"

namespace gcmap::python {
namespace {

LabelTable make_table(const std::vector<std::tuple<int, std::string, std::vector<int>>>& rows) {
  LabelTable t;
  for (const auto& [id, name, rgba] : rows) {
    LabelEntry e = make_label_entry(id, name);
    if (!rgba.empty()) {
      if (rgba.size() != 3 && rgba.size() != 4)
        throw InvalidInputError("label table: colour of '" + name + "' needs 3 or 4 components");
      e.r = static_cast<std::uint8_t>(rgba[0]), e.g = static_cast<std::uint8_t>(rgba[1]),
      e.b = static_cast<std::uint8_t>(rgba[2]);
      e.a = rgba.size() == 4 ? static_cast<std::uint8_t>(rgba[3]) : 255;
    }
    t.entries.push_back(e);
  }
  return t;
}

std::vector<std::tuple<int, std::string, std::vector<int>>> table_rows(const LabelTable& t) {
  std::vector<std::tuple<int, std::string, std::vector<int>>> out;
  for (const auto& e : t.entries) out.emplace_back(e.id, e.name, std::vector<int>{e.r, e.g, e.b, e.a});
  return out;
}

Labels make_labels(const Eigen::VectorXi& ids,
                   const std::vector<std::tuple<int, std::string, std::vector<int>>>& table) {
  Labels l{ids, make_table(table)};
  complete_label_table(l);
  return l;
}

}  // namespace

void bind_io(py::module_& m) {
  using Table = std::vector<std::tuple<int, std::string, std::vector<int>>>;
  py::class_<Labels>(m, "Labels",
                     "Per-vertex label ids (int32, #V) with their table of (id, name, [r, g, b, a]).")
      .def(py::init(&make_labels), py::arg("ids"), py::arg("table") = Table{},
           "ids: int32 (#V,), -1 for unlabelled; table: list of (id, name, [r, g, b, a]); ids missing from "
           "the "
           "table get generated names and colours.")
      .def_readonly("ids", &Labels::ids)
      .def_property_readonly("table", [](const Labels& l) { return table_rows(l.table); })
      .def("name_of", [](const Labels& l, int id) { return l.table.name_of(id); })
      .def("__len__", [](const Labels& l) { return l.ids.size(); });

  py::class_<io::SurfaceFile>(m, "Surface",
                              "A surface file's contents: vertices (#V×3 float64), faces (#F×3 int32).")
      .def_property_readonly(
          "vertices", [](const io::SurfaceFile& s) -> const Eigen::MatrixX3d& { return s.mesh.V; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "faces", [](const io::SurfaceFile& s) -> const Eigen::MatrixX3i& { return s.mesh.F; },
          py::return_value_policy::reference_internal)
      .def_readonly("uv", &io::SurfaceFile::uv)
      .def_readonly("labels", &io::SurfaceFile::labels);

  m.def("read_surface", &io::read_surface, py::arg("path"),
        "Reads FreeSurfer, GIfTI .surf.gii, OBJ, PLY or OFF (format by magic bytes, then extension; .gz "
        "transparent).");
  m.def(
      "write_surface",
      [](const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
        io::write_surface(path, make_mesh(V, F));
      },
      py::arg("path"), py::arg("vertices"), py::arg("faces"),
      "Writes a surface atomically (format by extension).");
  m.def("read_labels", &io::read_labels, py::arg("path"), py::arg("expected_vertices") = -1,
        "Reads .annot, .label.gii, PLY labels or CSV; a count other than expected_vertices (when ≥ 0) is an "
        "error.");
  m.def("write_labels", &io::write_labels, py::arg("path"), py::arg("labels"));
  m.def("read_values", &io::read_values, py::arg("path"), py::arg("expected_vertices") = -1,
        "Reads one value per vertex (FreeSurfer curv, .shape.gii/.func.gii, CSV) as float64 (#V,).");
  m.def(
      "write_values",
      [](const std::string& path, const Eigen::VectorXd& x, const std::string& name) {
        io::write_values(path, x, name);
      },
      py::arg("path"), py::arg("values"), py::arg("column_name") = "value");

  py::class_<Correspondence>(m, "Correspondence",
                             "Per source input vertex: a target input face (corners, #S×3 int32) and "
                             "barycentric weights (#S×3 float64); "
                             "rows with corners -1 are unmapped.")
      .def_readonly("source_vertices", &Correspondence::source_vertices)
      .def_readonly("target_vertices", &Correspondence::target_vertices)
      .def_readonly("target_face", &Correspondence::target_face)
      .def_readonly("corners", &Correspondence::corners)
      .def_readonly("weights", &Correspondence::weights)
      .def_property_readonly(
          "space", [](const Correspondence& c) { return index_space_name(c.space); },
          "which vertices it indexes: 'input' (the files as given) or 'prepared' (a registration's own "
          "surfaces)")
      .def_property_readonly("mapped",
                             [](const Correspondence& c) {
                               Eigen::Matrix<bool, Eigen::Dynamic, 1> m(c.corners.rows());
                               for (int v = 0; v < m.size(); ++v) m[v] = c.is_mapped(v);
                               return m;
                             })
      .def(
          "transfer_values",
          [](const Correspondence& c, const Eigen::MatrixXd& x) { return c.transfer_values(x); },
          py::arg("values"),
          "Target values (#T×k) to the source vertices (#S×k) by the weights; NaN where unmapped.")
      .def(
          "transfer_labels",
          [](const Correspondence& c, const Eigen::VectorXi& l, int unmapped) {
            return c.transfer_labels(l, unmapped);
          },
          py::arg("labels"), py::arg("unmapped") = -1,
          "Target label ids (#T) to the source by the dominant corner.")
      .def(
          "save", [](const Correspondence& c, const std::string& path) { io::write_correspondence(path, c); },
          py::arg("path"), "Writes the binary .gcmcorr format (or the CSV export when path ends in .csv).");
  m.def("read_correspondence", &io::read_correspondence, py::arg("path"), py::arg("csv_target_vertices") = -1,
        "Reads (and validates) a correspondence written by gcmap register or Correspondence.save.");

  m.def(
      "read_landmarks", [](const std::string& path) { return io::read_landmarks_3d(path).points; },
      py::arg("path"),
      "Landmarks (#L×3) from menpo LJSON (iBUG-68 groups put in the standard order), CSV x,y,z or MeshLab "
      ".pp.");
}
}  // namespace gcmap::python
