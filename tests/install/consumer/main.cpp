// Generates a small hemisphere, prepares it and maps it through the installed library; exit 0 if the map
// passes its checks.
#include <cstdio>
#include <gcmap/map/map_surface.hpp>
#include <gcmap/prepare/prepare.hpp>
#include <gcmap/synth/synth_cortex.hpp>

int main() {
  gcmap::SynthOptions o;
  o.vertices = 2000;
  o.regions = 12;
  const gcmap::SynthSurface s = gcmap::synth_hemisphere(o);
  const gcmap::PreparedSurface p = gcmap::prepare_labeled_surface(s.mesh, s.labels);
  const gcmap::SurfaceMap m = gcmap::map_labeled_surface(p.surface, gcmap::MapMethod::Intrinsic);
  std::printf("%d vertices, %d regions, flipped %d, crooked %d\n", m.surface.mesh.num_vertices(),
              p.report.regions, m.map.checks.flipped, m.map.checks.crooked_edges);
  return m.map.checks.ok(true) && p.report.regions == 12 ? 0 : 1;
}
