#pragma once
// Files of a Correspondence.
//
// Binary (`.gcmcorr`, version 1, little-endian): the 8 magic bytes "GCMCORR\0", u32 version, u32 reserved
// (0), i64 source_vertices, i64 target_vertices, i64 target_faces (-1: unknown), then one 40-byte row per
// source vertex: i32 target_face, i32 corner[3], f64 weight[3]. The file size must match the header exactly;
// reading validates every row (Correspondence::validate) and names the file and the row at fault. CSV export
// (`.csv`): header target_v0,target_v1,target_v2,w0,w1,w2, one row per source vertex, empty cells (NaN) where
// unmapped. The CSV carries no target vertex count, so reading one needs it from the caller.
#include <string>
#include <string_view>

#include "gcmap/mesh/correspondence.hpp"

namespace gcmap::io {

std::string serialize_correspondence(const Correspondence& c);
Correspondence parse_correspondence(std::string_view bytes, const std::string& name);
std::string serialize_correspondence_csv(const Correspondence& c);
/// Reads the CSV export; target_vertices must be given (e.g. the length of the data to transfer).
Correspondence parse_correspondence_csv(std::string_view bytes, const std::string& name,
                                        long long target_vertices);

/// By extension: `.csv` (needs target_vertices), anything else the binary format (checked by magic).
void write_correspondence(const std::string& path, const Correspondence& c);
Correspondence read_correspondence(const std::string& path, long long csv_target_vertices = -1);
/// True when the file starts with the binary magic.
bool is_correspondence_file(const std::string& path);

}  // namespace gcmap::io
