#pragma once
// The two vertex indexings of a surface: as the user gave it and as the pipeline prepared it.

namespace gcmap {

/// Which vertex indexing a per-vertex array or a correspondence is in: the surface as read (input) or as
/// prepared (after repair, the medial-wall cut, clean-up and every edge split).
enum class IndexSpace { Input, Prepared };
/// "input" or "prepared".
const char* index_space_name(IndexSpace s);

}  // namespace gcmap
