#include "gcmap/io/io.hpp"

#include <cmath>

#include "gcmap/errors.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/number_format.hpp"

namespace gcmap::io {
namespace {

bool magic3(const std::string& b, unsigned char a, unsigned char c, unsigned char d) {
  return b.size() >= 3 && static_cast<unsigned char>(b[0]) == a && static_cast<unsigned char>(b[1]) == c &&
         static_cast<unsigned char>(b[2]) == d;
}

// Extension-based guess; `fs_default` returns FreeSurferSurface for extension-less names.
bool format_from_name(const std::string& path, Format& f) {
  const std::string n = base_name_lower(path);
  if (ends_with(n, ".gii"))
    f = Format::Gifti;
  else if (ends_with(n, ".obj"))
    f = Format::Obj;
  else if (ends_with(n, ".ply"))
    f = Format::Ply;
  else if (ends_with(n, ".off"))
    f = Format::Off;
  else if (ends_with(n, ".vtk"))
    f = Format::Vtk;
  else if (ends_with(n, ".csv") || ends_with(n, ".txt"))
    f = Format::Csv;
  else if (ends_with(n, ".annot"))
    f = Format::FreeSurferAnnot;
  else if (ends_with(n, ".label"))
    f = Format::FreeSurferLabel;
  else
    return false;
  return true;
}

void check_count(const std::string& path, long long got, int expected, const char* what) {
  if (expected >= 0 && got != expected)
    throw IoError(path + ": has " + std::to_string(got) + " " + what + " but the surface has " +
                  std::to_string(expected) + " vertices");
}

Format detect_bytes(const std::string& path, const std::string& b) {
  if (magic3(b, 0xff, 0xff, 0xfe) || magic3(b, 0xff, 0xff, 0xfd)) return Format::FreeSurferSurface;
  if (magic3(b, 0xff, 0xff, 0xff)) return Format::FreeSurferCurv;
  if (b.compare(0, 4, "ply\n") == 0 || b.compare(0, 5, "ply\r\n") == 0) return Format::Ply;
  if (b.compare(0, 5, "<?xml") == 0 || b.compare(0, 6, "<GIFTI") == 0) return Format::Gifti;
  Format f;
  if (format_from_name(path, f)) return f;
  throw IoError(path +
                ": unknown file format (no known magic bytes, extension not one of .gii .obj .ply .off .vtk "
                ".csv .annot .label)");
}

}  // namespace

const char* format_name(Format f) {
  switch (f) {
    case Format::FreeSurferSurface:
      return "FreeSurfer surface";
    case Format::FreeSurferCurv:
      return "FreeSurfer curv";
    case Format::FreeSurferAnnot:
      return "FreeSurfer annotation";
    case Format::FreeSurferLabel:
      return "FreeSurfer label";
    case Format::Gifti:
      return "GIfTI";
    case Format::Obj:
      return "OBJ";
    case Format::Ply:
      return "PLY";
    case Format::Off:
      return "OFF";
    case Format::Vtk:
      return "VTK";
    case Format::Csv:
      return "CSV";
  }
  return "?";
}

Format detect_format(const std::string& path) {
  return detect_bytes(path, read_file_bytes(path));
}

Format output_format(const std::string& path) {
  Format f;
  if (format_from_name(path, f)) return f;
  const std::string n = base_name_lower(path);
  // FreeSurfer names: lh.white, rh.pial, lh.sphere.reg, lh.thickness ...
  if (n.rfind("lh.", 0) == 0 || n.rfind("rh.", 0) == 0 || n.find('.') == std::string::npos)
    return Format::FreeSurferSurface;
  throw IoError(path +
                ": cannot tell the output format from the name (use .gii .obj .ply .off .vtk .csv .annot, "
                "or a FreeSurfer name such as lh.white)");
}

SurfaceFile read_surface(const std::string& path) {
  const std::string bytes = read_file_bytes(path);
  SurfaceFile s;
  switch (detect_bytes(path, bytes)) {
    case Format::FreeSurferSurface:
      s.mesh = parse_freesurfer_surface(bytes, path);
      break;
    case Format::Obj:
      s = parse_obj(bytes, path);
      break;
    case Format::Ply:
      s = parse_ply(bytes, path);
      break;
    case Format::Off:
      s = parse_off(bytes, path);
      break;
    case Format::Gifti: {
      GiftiContents g = read_gifti(path);
      if (!g.mesh) throw IoError(path + ": GIfTI file has no surface (POINTSET + TRIANGLE arrays)");
      s.mesh = std::move(*g.mesh);
      break;
    }
    default:
      throw IoError(path + ": is a " + std::string(format_name(detect_bytes(path, bytes))) +
                    " file, not a surface");
  }
  if (s.mesh.num_vertices() == 0) throw IoError(path + ": surface has no vertices");
  if (s.mesh.num_faces() == 0) throw IoError(path + ": surface has no faces");
  // NaN or infinite coordinates are refused on reading: no command can use them (a picture of them is empty).
  for (int v = 0; v < s.mesh.num_vertices(); ++v)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(s.mesh.V(v, k)))
        throw IoError(path + ": vertex " + std::to_string(v) + " has a non-finite coordinate (" +
                      util::format_double(s.mesh.V(v, k)) + ")");
  return s;
}

void write_surface(const std::string& path, const SurfaceFile& s, const SurfaceWriteOptions& options) {
  switch (output_format(path)) {
    case Format::FreeSurferSurface:
      write_file_atomic(path, serialize_freesurfer_surface(s.mesh));
      break;
    case Format::Gifti:
      write_gifti_surface(path, s.mesh);
      break;
    case Format::Obj:
      write_file_atomic(path, serialize_obj(s));
      break;
    case Format::Ply:
      write_file_atomic(path, serialize_ply(s, options.ply_binary));
      break;
    case Format::Off:
      write_file_atomic(path, serialize_off(s));
      break;
    case Format::Vtk: {
      auto data = options.point_data;
      if (s.labels.size() == s.mesh.num_vertices() && s.mesh.num_vertices() > 0)
        data.insert(data.begin(), {"label", s.labels.cast<double>()});
      write_file_atomic(path, serialize_vtk(s.mesh, data));
      break;
    }
    default:
      throw IoError(path + ": surfaces cannot be written in this format");
  }
}

Labels read_labels(const std::string& path, int expected) {
  const std::string bytes = read_file_bytes(path);
  Labels l;
  Format f = detect_bytes(path, bytes);
  // An annot has no magic; one whose vertex count is negative starts with FF FF FF like a curv file. Named
  // .annot, it is read as an annot, so that the error is about the annot.
  if (f == Format::FreeSurferCurv && ends_with(base_name_lower(path), ".annot")) f = Format::FreeSurferAnnot;
  if (f == Format::FreeSurferLabel)
    throw IoError(
        path +
        ": is a FreeSurfer .label file (the vertex list of one region), not one label per vertex: "
        "give the parcellation it belongs to (e.g. label/lh.aparc.annot), a .label.gii, or a CSV with "
        "one label id per vertex");
  switch (f) {
    case Format::FreeSurferAnnot:
      l = parse_freesurfer_annot(bytes, path);
      break;
    case Format::Gifti: {
      GiftiContents g = read_gifti(path);
      if (!g.labels) throw IoError(path + ": GIfTI file has no integer label array");
      l = std::move(*g.labels);
      break;
    }
    case Format::Ply: {
      SurfaceFile s = parse_ply(bytes, path);
      if (s.labels.size() == 0) throw IoError(path + ": PLY file has no vertex property 'label'");
      l.ids = s.labels;
      break;
    }
    case Format::Csv: {
      CsvTable t = parse_csv(bytes, path);
      if (t.columns.size() != 1)
        throw IoError(path + ": has " + std::to_string(t.columns.size()) +
                      " columns; expected one label per line");
      l.ids.resize(t.columns[0].size());
      for (size_t i = 0; i < t.columns[0].size(); ++i) {
        const double x = t.columns[0][i];
        if (x != std::floor(x) || std::fabs(x) > 2147483647.0)
          throw IoError(path + ": row " + std::to_string(i + 1) + " is not an integer label");
        l.ids[i] = static_cast<int>(x);
      }
      break;
    }
    default:
      throw IoError(path + ": is a " + std::string(format_name(detect_bytes(path, bytes))) +
                    " file, not labels");
  }
  check_count(path, l.ids.size(), expected, "labels");
  complete_label_table(l);
  return l;
}

void write_labels(const std::string& path, const Labels& labels) {
  switch (output_format(path)) {
    case Format::FreeSurferAnnot:
      write_file_atomic(path, serialize_freesurfer_annot(labels, path));
      break;
    case Format::Gifti:
      write_gifti_labels(path, labels);
      break;
    case Format::Csv: {
      CsvTable t{{"label"}, {std::vector<double>(labels.ids.data(), labels.ids.data() + labels.ids.size())}};
      write_file_atomic(path, serialize_csv(t));
      break;
    }
    default:
      throw IoError(path + ": labels are written as .annot, .label.gii or .csv");
  }
}

Eigen::VectorXd read_values(const std::string& path, int expected) {
  const std::string bytes = read_file_bytes(path);
  Eigen::VectorXd v;
  switch (detect_bytes(path, bytes)) {
    case Format::FreeSurferCurv:
      v = parse_freesurfer_curv(bytes, path);
      break;
    case Format::Gifti: {
      GiftiContents g = read_gifti(path);
      if (!g.arrays.empty())
        v = g.arrays[0];
      else if (g.labels)
        v = g.labels->ids.cast<double>();
      else
        throw IoError(path + ": GIfTI file has no per-vertex data array");
      break;
    }
    case Format::Csv: {
      CsvTable t = parse_csv(bytes, path);
      if (t.columns.size() != 1)
        throw IoError(path + ": has " + std::to_string(t.columns.size()) +
                      " columns; expected one value per line");
      v = Eigen::Map<const Eigen::VectorXd>(t.columns[0].data(), t.columns[0].size());
      break;
    }
    default:
      throw IoError(path + ": is a " + std::string(format_name(detect_bytes(path, bytes))) +
                    " file, not per-vertex values");
  }
  check_count(path, v.size(), expected, "values");
  return v;
}

void write_values(const std::string& path, const Eigen::VectorXd& values, const std::string& column_name) {
  const std::string n = base_name_lower(path);
  if (ends_with(n, ".gii")) return write_gifti_values(path, values);
  if (ends_with(n, ".csv") || ends_with(n, ".txt")) {
    CsvTable t{{column_name}, {std::vector<double>(values.data(), values.data() + values.size())}};
    return write_file_atomic(path, serialize_csv(t));
  }
  if (n.find(".") != std::string::npos &&
      (n.rfind("lh.", 0) == 0 || n.rfind("rh.", 0) == 0 || n.find('.') == std::string::npos))
    return write_file_atomic(path, serialize_freesurfer_curv(values));
  if (n.find('.') == std::string::npos) return write_file_atomic(path, serialize_freesurfer_curv(values));
  throw IoError(path +
                ": values are written as FreeSurfer curv (lh.thickness), .shape.gii/.func.gii or .csv");
}

SurfaceLabel read_freesurfer_label(const std::string& path) {
  return parse_freesurfer_label(read_file_bytes(path), path);
}

}  // namespace gcmap::io
