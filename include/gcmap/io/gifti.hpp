#pragma once
// GIfTI: surfaces (.surf.gii), labels (.label.gii) and per-vertex data (.shape.gii, .func.gii). Read with
// expat and zlib (gifticlib's parser crashes on some malformed files, found by fuzzing); written by our own
// serializer through write_file_atomic, so every write error is an IoError (gifticlib ignores them).
#include <optional>
#include <string>
#include <vector>

#include "gcmap/mesh/labels.hpp"
#include "gcmap/mesh/mesh.hpp"

namespace gcmap::io {

/// What a GIfTI file holds. A label array is recognised by the file's label table plus an integer-valued
/// single column, not by its Intent (a shipped file declares NIFTI_INTENT_NORMAL for label data).
struct GiftiContents {
  std::optional<Mesh> mesh;
  std::optional<Labels> labels;
  std::vector<Eigen::VectorXd> arrays;  ///< other one-column arrays, in file order
};

/// Reads any GIfTI file (encodings ASCII, Base64Binary, GZipBase64Binary; either endianness and index order;
/// all NIFTI integer and float types). The document must nest as the GIfTI DTD says. Throws IoError naming
/// the file and the data array.
GiftiContents read_gifti(const std::string& path);

/// Writes a surface (POINTSET float32 + TRIANGLE int32), GZipBase64Binary, atomically.
void write_gifti_surface(const std::string& path, const Mesh& mesh);
/// Writes labels (NIFTI_INTENT_LABEL int32 with LabelTable), atomically.
void write_gifti_labels(const std::string& path, const Labels& labels);
/// Writes one per-vertex float32 array (NIFTI_INTENT_SHAPE), atomically.
void write_gifti_values(const std::string& path, const Eigen::VectorXd& values);

}  // namespace gcmap::io
