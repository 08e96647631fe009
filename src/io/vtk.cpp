// VTK legacy polydata writer.
#include "gcmap/errors.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::io {

std::string serialize_vtk(const Mesh& m,
                          const std::vector<std::pair<std::string, Eigen::VectorXd>>& point_data) {
  std::string out = "# vtk DataFile Version 3.0\nwritten by gcmap\nASCII\nDATASET POLYDATA\n";
  out += "POINTS " + std::to_string(m.num_vertices()) + " double\n";
  for (int v = 0; v < m.num_vertices(); ++v)
    out += util::format_double(m.V(v, 0)) + ' ' + util::format_double(m.V(v, 1)) + ' ' +
           util::format_double(m.V(v, 2)) + '\n';
  out += "POLYGONS " + std::to_string(m.num_faces()) + ' ' + std::to_string(4 * m.num_faces()) + '\n';
  for (int f = 0; f < m.num_faces(); ++f)
    out += "3 " + std::to_string(m.F(f, 0)) + ' ' + std::to_string(m.F(f, 1)) + ' ' +
           std::to_string(m.F(f, 2)) + '\n';
  if (!point_data.empty()) {
    out += "POINT_DATA " + std::to_string(m.num_vertices()) + '\n';
    for (const auto& [name, values] : point_data) {
      if (values.size() != m.num_vertices())
        throw InvalidInputError("point data '" + name + "' has " + std::to_string(values.size()) +
                                " values for " + std::to_string(m.num_vertices()) + " vertices");
      std::string safe = name;
      for (char& ch : safe)
        if (ch == ' ' || ch == '\t') ch = '_';
      out += "SCALARS " + safe + " double 1\nLOOKUP_TABLE default\n";
      for (int v = 0; v < values.size(); ++v) out += util::format_double(values[v]) + '\n';
    }
  }
  return out;
}

}  // namespace gcmap::io
