#pragma once
// What the binding files of gcmap._gcmap share: pybind11, the JSON → Python conversion, array → Mesh checks,
// and one bind_* function per pipeline stage (each file binds one: io, map, register, morph, cohort).
#include <Python.h>
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"
#include "gcmap/prepare/prepare.hpp"

namespace gcmap::python {

namespace py = pybind11;
using nlohmann::json;

/// JSON → Python objects through the json module (reports are small).
py::object to_python(const json& j);

/// A mesh from numpy arrays; InvalidInputError for an empty vertex array or a face naming a missing vertex.
Mesh make_mesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

/// A path from str or os.PathLike, or nothing when x is neither.
std::optional<std::string> path_of(py::handle x);

/// A labelled surface prepared for mapping, with the input it came from (gcmap.PreparedSurface).
struct Prepared {
  Mesh input;
  Labels labels;
  PreparedSurface prepared;
};

void bind_io(py::module_& m);        // Labels, Surface, Correspondence and the file readers/writers
void bind_map(py::module_& m);       // prepare, atlas_graph, map_surface
void bind_register(py::module_& m);  // register_prepared, register_arrays
void bind_morph(py::module_& m);     // morph_faces, morph_images (built with the morph stage)
void bind_cohort(py::module_& m);    // register_cohort, read_cohort, group_maps (built with the cohort stage)

}  // namespace gcmap::python
