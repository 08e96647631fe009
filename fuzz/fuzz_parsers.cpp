// libFuzzer entry points for every parser (one executable per FUZZ_* definition). Any gcmap::Error is an
// expected rejection; anything else (crash, sanitizer report, other exception) is a bug.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "gcmap/errors.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/gifti.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"
#include "gcmap/prepare/prepare.hpp"

using namespace gcmap;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
#if defined(FUZZ_freesurfer_surface)
    io::parse_freesurfer_surface(bytes, "fuzz");
#elif defined(FUZZ_freesurfer_curv)
    io::parse_freesurfer_curv(bytes, "fuzz");
#elif defined(FUZZ_freesurfer_annot)
    io::parse_freesurfer_annot(bytes, "fuzz");
#elif defined(FUZZ_freesurfer_label)
    io::parse_freesurfer_label(bytes, "fuzz");
#elif defined(FUZZ_obj)
    io::parse_obj(bytes, "fuzz");
#elif defined(FUZZ_ply)
    io::parse_ply(bytes, "fuzz");
#elif defined(FUZZ_off)
    io::parse_off(bytes, "fuzz");
#elif defined(FUZZ_csv)
    io::parse_csv(bytes, "fuzz");
#elif defined(FUZZ_gifti)
    // gifticlib reads from a path.
    static const std::string path = "/tmp/gcmap-fuzz-" + std::to_string(getpid()) + ".gii";
    if (FILE* f = std::fopen(path.c_str(), "wb")) {
      std::fwrite(data, 1, size, f);
      std::fclose(f);
      io::read_gifti(path);
    }
#elif defined(FUZZ_prepare)
    // OBJ text → validation, topology and the whole preparation with labels derived from the vertex index.
    io::SurfaceFile s = io::parse_obj(bytes, "fuzz");
    if (s.mesh.num_vertices() > 2000) return 0;
    Mesh m = s.mesh;
    validate_and_repair(m);
    Topology t(m);
    Labels l;
    l.ids.resize(s.mesh.num_vertices());
    for (int v = 0; v < l.ids.size(); ++v) l.ids[v] = v % 4 == 0 ? 0 : 1 + (v / 3) % 3;
    l.table.entries = {{0, "unknown"}, {1, "a"}, {2, "b"}, {3, "c"}};
    prepare_labeled_surface(s.mesh, l);
#else
#error "define one FUZZ_* target"
#endif
  } catch (const Error&) {
  }
  return 0;
}
