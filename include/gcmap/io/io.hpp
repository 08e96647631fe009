#pragma once
// The one entry point for files: formats are chosen by magic bytes, then by extension; ".gz" is transparent.
//
// Surfaces: FreeSurfer binary (lh.white, ...), GIfTI .surf.gii, OBJ, PLY, OFF; VTK (.vtk) for writing only.
// Labels:   FreeSurfer .annot, GIfTI .label.gii, PLY "label" property, CSV of integers (one per vertex).
// Values:   FreeSurfer curv (lh.thickness, lh.curv, lh.sulc), GIfTI .shape.gii/.func.gii, CSV.
// Writers never leave a partial file (temporary file, then rename).
#include <string>
#include <vector>

#include "gcmap/io/formats.hpp"
#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap::io {

enum class Format {
  FreeSurferSurface,
  FreeSurferCurv,
  FreeSurferAnnot,
  FreeSurferLabel,
  Gifti,
  Obj,
  Ply,
  Off,
  Vtk,
  Csv
};

/// Name of a format for messages ("FreeSurfer surface", "PLY", ...).
const char* format_name(Format f);

/// Format of an existing file (magic first, then extension). Throws IoError for unknown kinds.
Format detect_format(const std::string& path);
/// Format implied by an output path's extension; FreeSurfer surface for names like "lh.white" with no known
/// extension. Throws IoError when the name fits no writable format of this kind.
Format output_format(const std::string& path);

SurfaceFile read_surface(const std::string& path);
struct SurfaceWriteOptions {
  bool ply_binary = true;
  /// Extra per-vertex arrays for formats that carry them (VTK point data).
  std::vector<std::pair<std::string, Eigen::VectorXd>> point_data;
};
void write_surface(const std::string& path, const SurfaceFile& surface,
                   const SurfaceWriteOptions& options = {});
inline void write_surface(const std::string& path, const Mesh& mesh) {
  write_surface(path, SurfaceFile{mesh, {}, {}, {}});
}

/// Reads labels; when expected_vertices ≥ 0 a different count is an IoError naming both counts.
Labels read_labels(const std::string& path, int expected_vertices = -1);
void write_labels(const std::string& path, const Labels& labels);

/// Reads one value per vertex; when expected_vertices ≥ 0 a different count is an IoError.
Eigen::VectorXd read_values(const std::string& path, int expected_vertices = -1);
void write_values(const std::string& path, const Eigen::VectorXd& values,
                  const std::string& column_name = "value");

/// A generated subject's truth.csv (gcmap synth): per vertex its true base sphere point and its true image on
/// the base surface (columns base_sphere_x..z, base_x..z).
struct SurfaceTruth {
  Eigen::MatrixX3d sphere, points;  ///< #V × 3 each
};
/// Reads a truth.csv; when expected_vertices ≥ 0 a different row count is an IoError naming both counts.
SurfaceTruth read_truth(const std::string& path, int expected_vertices = -1);

/// FreeSurfer ASCII label file.
SurfaceLabel read_freesurfer_label(const std::string& path);

}  // namespace gcmap::io
