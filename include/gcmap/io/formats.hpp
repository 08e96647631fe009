#pragma once
// Per-format parsers and serializers over byte buffers (one pair per format). `name` is the file name used in
// error messages. Parsers validate every count against the buffer size before allocating and throw IoError
// naming the file and byte offset or line. Use the entry points in io.hpp unless a specific format is needed.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap::io {

using ColorMatrix = Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 4>;

/// A surface file's contents: the mesh plus the optional per-vertex fields some formats carry (empty when
/// absent).
struct SurfaceFile {
  Mesh mesh;
  Eigen::MatrixX2d uv;     ///< texture coordinates, #V×2 (OBJ)
  ColorMatrix colors;      ///< RGBA colours, #V×4 (PLY, OBJ "v x y z r g b")
  Eigen::VectorXi labels;  ///< integer label per vertex (PLY property "label")
};

/// FreeSurfer ASCII .label: a vertex subset with coordinates and a value each.
struct SurfaceLabel {
  Eigen::VectorXi vertices;
  Eigen::MatrixX3d coords;
  Eigen::VectorXd values;
};

// FreeSurfer binary triangle surface (magic FF FF FE; lh.white, lh.pial, lh.sphere.reg, ...).
Mesh parse_freesurfer_surface(std::string_view bytes, const std::string& name);
std::string serialize_freesurfer_surface(const Mesh& mesh);
// FreeSurfer "new" curv format (magic FF FF FF; lh.thickness, lh.curv, lh.sulc).
Eigen::VectorXd parse_freesurfer_curv(std::string_view bytes, const std::string& name);
std::string serialize_freesurfer_curv(const Eigen::VectorXd& values, int num_faces = 0);
// FreeSurfer MGH volume holding one float per vertex (width #V, height, depth and frames 1): a surface
// overlay that Freeview and mri_glmfit read (sig.mgh, beta.mgh). Write only.
std::string serialize_freesurfer_mgh(const Eigen::VectorXd& values);
// FreeSurfer annotation with embedded colour table. Vertices whose value matches no entry get kUnlabeled.
Labels parse_freesurfer_annot(std::string_view bytes, const std::string& name);
std::string serialize_freesurfer_annot(const Labels& labels, const std::string& name);
// FreeSurfer ASCII label (read only).
SurfaceLabel parse_freesurfer_label(std::string_view bytes, const std::string& name);

// Wavefront OBJ: v (optionally with r g b), vt, f with v/vt/vn; polygons are fan-triangulated.
SurfaceFile parse_obj(std::string_view bytes, const std::string& name);
std::string serialize_obj(const SurfaceFile& surface);
// Stanford PLY, ASCII and binary (either endianness); vertex x y z, red green blue [alpha], label; face
// lists.
SurfaceFile parse_ply(std::string_view bytes, const std::string& name);
std::string serialize_ply(const SurfaceFile& surface, bool binary = true);
// OFF.
SurfaceFile parse_off(std::string_view bytes, const std::string& name);
std::string serialize_off(const SurfaceFile& surface);

/// VTK legacy ASCII polydata with named point-data arrays (ParaView, Mindboggle). Write only.
std::string serialize_vtk(const Mesh& mesh,
                          const std::vector<std::pair<std::string, Eigen::VectorXd>>& point_data);

/// CSV of numbers: columns of equal length; a first line that is not numeric is a header. Returns columns.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;
};
CsvTable parse_csv(std::string_view bytes, const std::string& name);
std::string serialize_csv(const CsvTable& table);

}  // namespace gcmap::io
