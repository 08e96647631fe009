// pybind11 module gcmap._gcmap: the library's read/write, prepare, graph, map, register, morph and cohort
// calls over numpy arrays, one binding file per stage (bind_*.cpp). Outputs are returned without copies
// (Eigen results moved into the arrays: column-major, i.e. Fortran-ordered); inputs are converted once. The
// GIL is released during the long calls; gcmap's typed errors become the Python exceptions defined below,
// with the same one-line message.
#include "bindings.hpp"
#include "gcmap/errors.hpp"

namespace gcmap::python {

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

std::optional<std::string> path_of(py::handle x) {
  if (py::isinstance<py::str>(x) || py::hasattr(x, "__fspath__"))
    return py::str(py::module_::import("os").attr("fspath")(x)).cast<std::string>();
  return std::nullopt;
}

}  // namespace gcmap::python

namespace {

using namespace gcmap;
using namespace gcmap::python;

// Python exception classes mirroring gcmap/errors.hpp; the bases make them catchable as the builtin kinds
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

  bind_io(m);
  bind_map(m);
  bind_register(m);
#if GCMAP_PY_MORPH
  bind_morph(m);
  m.attr("has_morph") = true;
#else
  m.attr("has_morph") = false;
#endif
#if GCMAP_PY_COHORT
  bind_cohort(m);
  m.attr("has_cohort") = true;
#else
  m.attr("has_cohort") = false;
#endif
}
