#pragma once
// Deprecated (issue 26): this header used to hold gzip reads, atomic writes, temporaries and signals, the
// binary cursor, base64 and number formatting. Include what you use instead: gcmap/io/read_file.hpp,
// write_file.hpp, temporaries.hpp, file_names.hpp, cursor.hpp, gcmap/util/number_format.hpp,
// gcmap/util/text_encoding.hpp. Kept only for files other work owns (src/cohort/learn/, src/synth/,
// src/morph/surface_graph.cpp at the time of the split); neither the Python binding nor the installed
// consumers use it. Remove it once nothing includes it.
#include "gcmap/io/cursor.hpp"
#include "gcmap/io/file_names.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/temporaries.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/number_format.hpp"
#include "gcmap/util/text_encoding.hpp"

namespace gcmap::io {
using util::base64_encode;
using util::format_double;
using util::xml_escape;
}  // namespace gcmap::io
