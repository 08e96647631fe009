// gcmap._gcmap: preparation, the atlas graph and the planar map of one surface (as gcmap prepare, graph,
// map).
#include "bindings.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/map/map_report.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/mesh/topology.hpp"

namespace gcmap::python {
namespace {

Prepared prepare(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Labels& labels,
                 const std::vector<std::string>& cut) {
  Prepared p{make_mesh(V, F), labels, {}};
  if (labels.ids.size() != V.rows())
    throw InvalidInputError("labels: " + std::to_string(labels.ids.size()) + " entries for " +
                            std::to_string(V.rows()) + " vertices");
  PrepareOptions o;
  o.cut = cut;
  p.prepared = prepare_labeled_surface(p.input, p.labels, o);
  return p;
}

struct MapResult {
  Eigen::MatrixX3d vertices;  // prepared surface (may have more vertices than the input)
  Eigen::MatrixX3i faces;
  Eigen::VectorXi face_labels;
  Eigen::MatrixX2d uv;        // per prepared vertex
  Eigen::MatrixX2d input_uv;  // per input vertex, NaN where cut away
  json report;
};

MapResult map_surface(const Prepared& p, const std::string& method_name) {
  const MapMethod method = parse_map_method(method_name);
  SurfaceMap sm = map_labeled_surface(p.prepared.surface, method);
  const LabeledSurface& s = sm.surface;
  measure_distortion(s.mesh, sm.map.uv, sm.map.checks);
  MapResult r;
  r.vertices = s.mesh.V;
  r.faces = s.mesh.F;
  r.face_labels = s.face_labels;
  r.uv = sm.map.uv;
  r.input_uv = s.to_space({IndexSpace::Prepared, sm.map.uv}, IndexSpace::Input).values;
  // The library's map report, as `gcmap map` writes it (map, graph, extra_chords_split, ok), with the
  // preparation.
  r.report = map_report(sm, method, MapOptions{}.spread);
  r.report["prepare"] = p.prepared.report.to_json(s.table);
  r.report["seconds"] = {{"total", sm.seconds_total}};
  return r;
}

}  // namespace

void bind_map(py::module_& m) {
  py::class_<Prepared>(m, "PreparedSurface",
                       "A labelled surface cut to a disk with clean regions (METHOD §1).")
      .def_property_readonly(
          "vertices", [](const Prepared& p) -> const Eigen::MatrixX3d& { return p.prepared.surface.mesh.V; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "faces", [](const Prepared& p) -> const Eigen::MatrixX3i& { return p.prepared.surface.mesh.F; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "face_labels",
          [](const Prepared& p) -> const Eigen::VectorXi& { return p.prepared.surface.face_labels; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "input_vertex",
          [](const Prepared& p) {
            const LabeledSurface& s = p.prepared.surface;
            Eigen::VectorXi iv(s.mesh.num_vertices());
            for (int v = 0; v < iv.size(); ++v) iv[v] = s.original_vertex(v);
            return iv;
          },
          "per prepared vertex: its input vertex, or -1 for vertices inserted by splits")
      .def_property_readonly("report", [](const Prepared& p) {
        return to_python(p.prepared.report.to_json(p.prepared.surface.table));
      });
  m.def(
      "prepare",
      [](const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const Labels& labels,
         const std::vector<std::string>& cut) {
        py::gil_scoped_release release;
        return prepare(V, F, labels, cut);
      },
      py::arg("vertices"), py::arg("faces"), py::arg("labels"), py::arg("cut") = std::vector<std::string>{},
      "Validates, cuts the medial wall (labels in `cut`, by name or id; default the usual medial-wall names) "
      "and "
      "cleans the regions. vertices: #V×3 float64; faces: #F×3 int; labels: gcmap.Labels with #V ids.");
  m.def(
      "atlas_graph",
      [](const Prepared& p) {
        const LabeledSurface& s = p.prepared.surface;
        json g;
        {
          py::gil_scoped_release release;
          const Topology topo(s.mesh);
          g = graph_to_json(extract_atlas_graph(s.mesh, topo, s.face_labels), s.mesh, s.table);
        }
        return to_python(g);
      },
      py::arg("prepared"), "The atlas graph (nodes, edges, regions, statistics as in Table 3.1) as a dict.");

  py::class_<MapResult>(m, "PlanarMap", "A checked planar map of a prepared surface.")
      .def_readonly("vertices", &MapResult::vertices, "prepared surface vertices (#V'×3)")
      .def_readonly("faces", &MapResult::faces, "prepared surface faces (#F'×3)")
      .def_readonly("face_labels", &MapResult::face_labels)
      .def_readonly("uv", &MapResult::uv, "planar positions per prepared vertex (#V'×2)")
      .def_readonly("input_uv", &MapResult::input_uv,
                    "planar positions per input vertex (#V×2), NaN where cut")
      .def_property_readonly("report", [](const MapResult& r) { return to_python(r.report); });
  m.def(
      "map_surface",
      [](const Prepared& p, const std::string& method) {
        py::gil_scoped_release release;
        return map_surface(p, method);
      },
      py::arg("prepared"), py::arg("method") = "intrinsic",
      "Maps a prepared surface onto the unit disk: method 'intrinsic' (default), 'uniform', 'disk' or "
      "'harmonic'.");
}
}  // namespace gcmap::python
