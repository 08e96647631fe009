// pybind11 module gcmap._gcmap: the library's read/write, prepare, graph, map and register calls over numpy
// arrays. Outputs are returned without copies (Eigen results moved into the arrays: column-major, i.e.
// Fortran-ordered); inputs are converted once. The GIL is released during the long calls; gcmap's typed
// errors become the Python exceptions defined below, with the same one-line message.
#include <Python.h>
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/errors.hpp"
#include "gcmap/graph/atlas_graph.hpp"
#include "gcmap/io/correspondence.hpp"
#include "gcmap/io/io.hpp"
#include "gcmap/io/landmarks.hpp"
#include "gcmap/map/map_report.hpp"
#include "gcmap/map/map_surface.hpp"
#include "gcmap/mesh/correspondence.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/prepare/face_labels.hpp"
#include "gcmap/prepare/prepare.hpp"
#include "gcmap/register/compare_graphs.hpp"
#include "gcmap/register/match_labels.hpp"
#include "gcmap/register/refine_graphs.hpp"
#include "gcmap/register/register_pair.hpp"
#if GCMAP_PY_MORPH
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "gcmap/morph/register_face_pair.hpp"
#include "gcmap/morph/register_image_pair.hpp"
#endif
#if GCMAP_PY_COHORT
#include "gcmap/cohort/cohort_store.hpp"
#include "gcmap/cohort/learn/group_stats.hpp"
#include "gcmap/cohort/register_cohort.hpp"
#endif
#include "gcmap/register/register_surfaces.hpp"

namespace py = pybind11;
using namespace gcmap;
using nlohmann::json;

namespace {

// JSON → Python objects through the json module (reports are small).
py::object to_python(const json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

Mesh make_mesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  if (V.rows() == 0) throw InvalidInputError("vertices: empty array (expected n×3 float)");
  Mesh m{V, F};
  for (int f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if (F(f, k) < 0 || F(f, k) >= V.rows())
        throw InvalidInputError("faces: row " + std::to_string(f) + " names vertex " +
                                std::to_string(F(f, k)) + ", but there are " + std::to_string(V.rows()) +
                                " vertices");
  return m;
}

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

// A labelled surface prepared for mapping, with the input it came from.
struct Prepared {
  Mesh input;
  Labels labels;
  PreparedSurface prepared;
};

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

struct RegisterResult {
  Correspondence correspondence;
  Eigen::MatrixX3d deformed;  // prepared source vertices on the target surface
  Eigen::MatrixX3i source_faces;
  json report;
};

RegisterResult result_of(const PairRegistration& p, const PairOptions& o, int source_input_vertices,
                         const Mesh& target_input) {
  const Registration& r = p.registration;
  RegisterResult out;
  out.correspondence = input_correspondence(r, source_input_vertices, target_input);
  out.deformed = r.deformed;
  out.source_faces = r.source.surface.mesh.F;
  out.report = {
      {"method", registration_method_name(o.method)},
      {"seconds", {{"total", r.seconds}}},
      {"flipped_faces", r.h_checks.flipped},
      {"degenerate_faces", r.h_checks.degenerate},
      {"relaxed_vertices", r.relaxed_vertices},
      {"refinement", p.refinement ? refine_report_to_json(*p.refinement, o.refine) : json(nullptr)}};
  if (p.alignment)
    out.report["alignment"] = {{"moved_vertices", p.alignment->moved_vertices},
                               {"steps", p.alignment->steps},
                               {"flipped", p.alignment->flipped},
                               {"mismatch_before", p.alignment->mismatch_before},
                               {"mismatch_after", p.alignment->mismatch_after},
                               {"seconds", {{"total", p.alignment->seconds}}}};
  return out;
}

PairOptions pair_options(const std::string& method, int relax_range, const std::string& align) {
  if (relax_range < 0 || relax_range > 3) throw InvalidInputError("relax_range: must be 0..3");
  PairOptions o;
  o.method = parse_registration_method(method);
  o.relax_range = relax_range;
  o.align = parse_feature_kinds(align);
  return o;
}

// What 'gcmap register' runs (register_pair): refinement when the graphs differ, then registration with both
// maps relaxing their virtual curves.
RegisterResult register_prepared(const Prepared& src, const Prepared& tgt, const std::string& method,
                                 int relax_range, const std::string& align) {
  const PairOptions o = pair_options(method, relax_range, align);
  return result_of(register_pair(src.prepared, tgt.prepared, o), o, src.input.num_vertices(), tgt.input);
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
  RegisterResult out = result_of(p, po.pair, a.num_vertices(), b);
  out.report["label_matching"] = label_match_to_json(p.label_match);
  out.report["label_parts"] = label_parts_to_json(p.split_parts, p.kept_parts);
  return out;
}

// A path from str or os.PathLike, or nothing when x is neither.
[[maybe_unused]] std::optional<std::string> path_of(py::handle x) {
  if (py::isinstance<py::str>(x) || py::hasattr(x, "__fspath__"))
    return py::str(py::module_::import("os").attr("fspath")(x)).cast<std::string>();
  return std::nullopt;
}

#if GCMAP_PY_MORPH
// numpy uint8 (h, w, 3) → RgbImage (one copy into the library's row-major layout).
RgbImage rgb_from_array(py::handle x, const std::string& what) {
  py::array a = py::array::ensure(x);
  if (!a || a.ndim() != 3 || a.shape(2) != 3 || !a.dtype().is(py::dtype::of<std::uint8_t>()))
    throw InvalidInputError(what + ": expected a uint8 array of shape (height, width, 3) or a path");
  auto c = py::array_t<std::uint8_t, py::array::c_style>::ensure(a);
  RgbImage im(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::copy(c.data(), c.data() + im.pixels.size(), im.pixels.begin());
  return im;
}

// RgbImage → numpy uint8 (h, w, 3) owning the moved pixels (no copy).
py::array rgb_to_array(RgbImage&& im) {
  auto* v = new std::vector<std::uint8_t>(std::move(im.pixels));
  py::capsule owner(v, [](void* p) { delete static_cast<std::vector<std::uint8_t>*>(p); });
  return py::array_t<std::uint8_t>(
      {static_cast<py::ssize_t>(im.height), static_cast<py::ssize_t>(im.width), py::ssize_t{3}}, v->data(),
      owner);
}

RgbImage image_arg(py::handle x, const std::string& what, std::string& name) {
  if (auto p = path_of(x)) {
    name = *p;
    return morph::read_image(*p);
  }
  name = what;
  return rgb_from_array(x, what);
}

io::ImageLandmarks landmarks_arg(py::handle x, const std::string& what, std::string& name) {
  if (auto p = path_of(x)) {
    name = *p;
    return io::read_image_landmarks(*p);
  }
  name = what;
  Eigen::MatrixXd m;
  try {
    m = x.cast<Eigen::MatrixXd>();
  } catch (const py::cast_error&) {
    throw InvalidInputError(what + ": expected a (k, 2) float array of x, y pixels or a path");
  }
  if (m.cols() != 2)
    throw InvalidInputError(what + ": expected a (k, 2) float array, got " + std::to_string(m.cols()) +
                            " columns");
  return io::ImageLandmarks{m};
}

morph::LabelImage labels_arg(py::handle x, const std::string& what, std::string& name) {
  if (auto p = path_of(x)) {
    name = *p;
    return morph::read_label_image(*p);
  }
  name = what;
  py::array a = py::array::ensure(x);
  if (a && a.ndim() == 3) return morph::label_image_from_rgb(rgb_from_array(a, what), what);
  if (!a || a.ndim() != 2 || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    throw InvalidInputError(
        what +
        ": expected an integer array (height, width), a uint8 (height, width, 3) colour image or a path");
  auto c = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(a);
  return morph::label_image_from_ids(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)),
                                     std::vector<int>(c.data(), c.data() + c.size()), what);
}

// 'gcmap morph-image' without the pictures: the registration kept, frames rendered on demand.
struct ImageMorphResult {
  morph::ImagePairRegistration pair;
  RgbImage a, b;
  json report;
};

void check_t(double t) {
  if (!(t >= 0 && t <= 1)) throw InvalidInputError("t must be between 0 and 1");
}
#endif

#if GCMAP_PY_MORPH
// 'gcmap morph' from arrays: the target moved onto the source by the landmark similarity (unless align is
// false), both scans made disks with their landmarks inserted, the landmark graph built on both, registered;
// frames are the source's vertices (fill patches left out) moved along t, the last one on the target.
struct FaceMorphResult {
  Correspondence correspondence;  // source input vertex -> target input face and barycentric weights
  Eigen::MatrixX3i faces;         // of every frame
  std::vector<Eigen::MatrixX3d> frames;
  json report;
};

FaceMorphResult morph_faces(const Eigen::MatrixX3d& sv, const Eigen::MatrixX3i& sf,
                            const Eigen::MatrixX3d& sl, const Eigen::MatrixX3d& tv,
                            const Eigen::MatrixX3i& tf, const Eigen::MatrixX3d& tl, const std::string& graph,
                            int frames, bool align, const std::string& method, double max_distance) {
  if (frames < 2 || frames > 1000) throw InvalidInputError("frames: must be between 2 and 1000");
  morph::FacePairOptions o;
  o.graph = graph;
  o.method = parse_registration_method(method);
  o.max_distance = max_distance;
  o.align = align;
  morph::FaceInput a, b;
  a.mesh = make_mesh(sv, sf), a.landmarks = sl, a.name = "source", a.landmarks_name = "source landmarks";
  b.mesh = make_mesh(tv, tf), b.landmarks = tl, b.name = "target", b.landmarks_name = "target landmarks";
  const morph::FacePairRegistration r = morph::register_face_pair(a, b, o);
  FaceMorphResult out;
  out.faces = r.output_mesh.mesh.F;
  for (int i = 0; i < frames; ++i)
    out.frames.push_back(morph::face_pair_frame(r, static_cast<double>(i) / (frames - 1)));
  out.correspondence = r.correspondence;  // weights are read in the aligned target
  out.report = r.report;
  return out;
}
#endif

// Python exception classes mirroring gcmap/errors.hpp; the bases make them catchable as the builtin kinds
// too.
PyObject *g_error, *g_invalid, *g_topology, *g_solver, *g_io;

PyObject* new_exception(py::module_& m, const char* name, PyObject* base, PyObject* builtin) {
  py::tuple bases =
      builtin ? py::make_tuple(py::handle(base), py::handle(builtin)) : py::make_tuple(py::handle(base));
  const std::string full = std::string("gcmap.") + name;
  PyObject* e = PyErr_NewException(full.c_str(), bases.ptr(), nullptr);
  if (!e) throw py::error_already_set();
  m.attr(name) = py::handle(e);
  return e;
}

}  // namespace

PYBIND11_MODULE(_gcmap, m) {
  m.doc() = "gcmap: graph-constrained surface mapping (C++ library bindings)";
  g_error = new_exception(m, "Error", PyExc_Exception, nullptr);
  g_invalid = new_exception(m, "InvalidInputError", g_error, PyExc_ValueError);
  g_topology = new_exception(m, "TopologyError", g_error, PyExc_ValueError);
  g_solver = new_exception(m, "SolverError", g_error, PyExc_RuntimeError);
  g_io = new_exception(m, "IoError", g_error, PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidInputError& e) {
      PyErr_SetString(g_invalid, e.what());
    } catch (const TopologyError& e) {
      PyErr_SetString(g_topology, e.what());
    } catch (const SolverError& e) {
      PyErr_SetString(g_solver, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(g_io, e.what());
    } catch (const Error& e) {
      PyErr_SetString(g_error, e.what());
    }
  });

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
  m.def(
      "read_landmarks", [](const std::string& path) { return io::read_landmarks_3d(path).points; },
      py::arg("path"),
      "Landmarks (#L×3) from menpo LJSON (iBUG-68 groups put in the standard order), CSV x,y,z or MeshLab "
      ".pp.");
#if GCMAP_PY_MORPH
  py::class_<FaceMorphResult>(m, "FaceMorph",
                              "A landmark-graph registration of two disk-like surfaces and its morph.")
      .def_readonly("correspondence", &FaceMorphResult::correspondence)
      .def_readonly("faces", &FaceMorphResult::faces,
                    "faces of every frame (the source's, fill patches left out)")
      .def_readonly("frames", &FaceMorphResult::frames,
                    "vertex positions per frame (#V×3 each): t = 0 the source, t = 1 on the target")
      .def_property_readonly("report", [](const FaceMorphResult& r) { return to_python(r.report); });
  m.def(
      "morph_faces",
      [](const Eigen::MatrixX3d& sv, const Eigen::MatrixX3i& sf, const Eigen::MatrixX3d& sl,
         const Eigen::MatrixX3d& tv, const Eigen::MatrixX3i& tf, const Eigen::MatrixX3d& tl,
         const std::string& graph, int frames, bool align, const std::string& method, double max_distance) {
        py::gil_scoped_release release;
        return morph_faces(sv, sf, sl, tv, tf, tl, graph, frames, align, method, max_distance);
      },
      py::arg("source_vertices"), py::arg("source_faces"), py::arg("source_landmarks"),
      py::arg("target_vertices"), py::arg("target_faces"), py::arg("target_landmarks"), py::arg("graph") = "",
      py::arg("frames") = 20, py::arg("align") = true, py::arg("method") = "intrinsic",
      py::arg("max_distance") = 0.0,
      "As 'gcmap morph' without colours and pictures (morph::register_face_pair, the same pipeline): graph "
      "'' "
      "(ibug68 for 68 landmarks, else auto), 'ibug68', 'auto' or a JSON graph file; method 'intrinsic', "
      "'uniform' or "
      "'disk'; max_distance: how far a landmark may lie from its surface (0: 5% of the surface's size).");

  py::class_<ImageMorphResult>(m, "ImageMorph",
                               "Two images registered through their feature graphs, frames on demand.")
      .def_property_readonly(
          "report", [](const ImageMorphResult& r) { return to_python(r.report); },
          "the registration diagnostics as gcmap morph-image's report.json (no frames, no total time)")
      .def_property_readonly("width", [](const ImageMorphResult& r) { return r.a.width; })
      .def_property_readonly("height", [](const ImageMorphResult& r) { return r.a.height; })
      .def_property_readonly(
          "faces",
          [](const ImageMorphResult& r) -> const Eigen::MatrixX3i& {
            return r.pair.registration.a.image.mesh.F;
          },
          py::return_value_policy::reference_internal, "A's mesh (#F×3)")
      .def_property_readonly(
          "vertices",
          [](const ImageMorphResult& r) -> Eigen::MatrixX2d {
            return r.pair.registration.a.image.mesh.V.leftCols<2>();
          },
          "A's mesh vertices in A's pixels (#V×2)")
      .def_property_readonly(
          "warped",
          [](const ImageMorphResult& r) -> const Eigen::MatrixX2d& { return r.pair.registration.warped; },
          py::return_value_policy::reference_internal, "A's mesh vertices carried into B's pixels (#V×2)")
      .def_property_readonly(
          "landmarks_a",
          [](const ImageMorphResult& r) -> const Eigen::MatrixX2d& { return r.pair.landmarks_a.points; },
          py::return_value_policy::reference_internal, "landmarks used (#L×2; detected ones for faces)")
      .def_property_readonly(
          "landmarks_b",
          [](const ImageMorphResult& r) -> const Eigen::MatrixX2d& { return r.pair.landmarks_b.points; },
          py::return_value_policy::reference_internal)
      .def(
          "frame",
          [](const ImageMorphResult& r, double t) {
            check_t(t);
            RgbImage f;
            {
              py::gil_scoped_release release;
              f = morph::image_pair_frame(r.pair, r.a, r.b, t);
            }
            return rgb_to_array(std::move(f));
          },
          py::arg("t"),
          "The frame at t in [0, 1], uint8 (height, width, 3) at A's size: t = 0 is A, t = 1 is B.")
      .def(
          "frames",
          [](const ImageMorphResult& r, int count) {
            if (count < 2 || count > 1000)
              throw InvalidInputError("frames: count must be between 2 and 1000");
            std::vector<RgbImage> fs;
            {
              py::gil_scoped_release release;
              for (int i = 0; i < count; ++i)
                fs.push_back(morph::image_pair_frame(r.pair, r.a, r.b, double(i) / (count - 1)));
            }
            py::list out;
            for (auto& f : fs) out.append(rgb_to_array(std::move(f)));
            return out;
          },
          py::arg("count"),
          "`count` frames at t = i / (count - 1), as gcmap morph-image --frames writes them.")
      .def(
          "carry_points",
          [](const ImageMorphResult& r, const Eigen::MatrixXd& p) -> Eigen::MatrixX2d {
            if (p.cols() != 2) throw InvalidInputError("points: expected a (k, 2) array of x, y pixels in A");
            py::gil_scoped_release release;
            return morph::carry_points(r.pair.registration, p);
          },
          py::arg("points_a"),
          "Points of A (pixels, (k, 2)) carried into B's pixels through the registration.");
  m.def(
      "morph_images",
      [](py::object a, py::object b, py::object landmarks_a, py::object landmarks_b, py::object labels_a,
         py::object labels_b, bool detect_faces, int border_points, double max_edge, int edge_points,
         int island_sectors, double boundary_tolerance) {
        const bool by_landmarks = !landmarks_a.is_none() || !landmarks_b.is_none();
        const bool by_labels = !labels_a.is_none() || !labels_b.is_none();
        if (int(by_landmarks) + int(detect_faces) + int(by_labels) != 1)
          throw InvalidInputError(
              "give one of: landmarks_a and landmarks_b, detect_faces, or labels_a and labels_b");
        if (by_landmarks && (landmarks_a.is_none() || landmarks_b.is_none()))
          throw InvalidInputError("landmarks_a and landmarks_b go together");
        if (by_labels && (labels_a.is_none() || labels_b.is_none()))
          throw InvalidInputError("labels_a and labels_b go together");
        using Kind = morph::ImagePairFeatures::Kind;
        morph::ImagePairFeatures f;
        if (by_landmarks) {  // the files before the images, as the CLI
          f.kind = Kind::Landmarks;
          f.landmarks_a = landmarks_arg(landmarks_a, "landmarks_a", f.landmarks_name_a);
          f.landmarks_b = landmarks_arg(landmarks_b, "landmarks_b", f.landmarks_name_b);
        } else if (by_labels) {
          f.kind = Kind::Labels;
          f.labels_a = labels_arg(labels_a, "labels_a", f.labels_name_a);
          f.labels_b = labels_arg(labels_b, "labels_b", f.labels_name_b);
        } else {
          f.kind = Kind::DetectFaces;
        }
        auto r = std::make_unique<ImageMorphResult>();
        r->a = image_arg(a, "a", f.name_a);
        r->b = image_arg(b, "b", f.name_b);
        morph::ImagePairOptions o;
        o.border_points = border_points, o.max_edge = max_edge, o.edge_points = edge_points;
        o.island_sectors = island_sectors, o.boundary_tolerance = boundary_tolerance;
        const std::string name_a = f.name_a, name_b = f.name_b;
        {
          py::gil_scoped_release release;
          r->pair = morph::register_image_pair(r->a, r->b, std::move(f), o);
        }
        r->report = r->pair.report;
        if (path_of(a)) r->report["a"]["file"] = name_a;  // as the CLI's report, for images given by path
        if (path_of(b)) r->report["b"]["file"] = name_b;
        return r;
      },
      py::arg("a"), py::arg("b"), py::kw_only(), py::arg("landmarks_a") = py::none(),
      py::arg("landmarks_b") = py::none(), py::arg("labels_a") = py::none(), py::arg("labels_b") = py::none(),
      py::arg("detect_faces") = false, py::arg("border_points") = 3, py::arg("max_edge") = 0.0,
      py::arg("edge_points") = 3, py::arg("island_sectors") = 6, py::arg("boundary_tolerance") = 1.5,
      "As 'gcmap morph-image' without writing files. a, b: uint8 (h, w, 3) arrays or image paths. Features, "
      "one kind: "
      "landmarks_a/_b ((k, 2) pixels or CSV/JSON files), detect_faces (dlib iBUG-68), or labels_a/_b (label "
      "images: "
      "int (h, w) ids, uint8 (h, w, 3) flat colours, or PNG paths). Returns a gcmap.ImageMorph.");
  m.attr("has_morph") = true;
#else
  m.attr("has_morph") = false;
#endif
#if GCMAP_PY_COHORT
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
        if (relax_range < 0 || relax_range > 3) throw InvalidInputError("relax_range: must be 0..3");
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
        return to_python(cohort_run_report_json(r, ro.method));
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
  m.attr("has_cohort") = true;
#else
  m.attr("has_cohort") = false;
#endif
}
