#include "gcmap/render/html_page.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "gcmap/errors.hpp"
#include "gcmap/io/bytes.hpp"
#include "gcmap/io/formats.hpp"

#ifndef GCMAP_NIIVUE_SOURCE_BUNDLE
#define GCMAP_NIIVUE_SOURCE_BUNDLE ""
#endif
#ifndef GCMAP_NIIVUE_INSTALLED_BUNDLE
#define GCMAP_NIIVUE_INSTALLED_BUNDLE ""
#endif

namespace gcmap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string data_url(const std::string& bytes) {
  return "data:application/octet-stream;base64," + io::base64_encode(bytes);
}

std::string hex_colour(const LabelEntry* e) {
  char buf[8];
  if (!e) return "#cccccc";
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", e->r, e->g, e->b);
  return buf;
}

// The map as SVG in a 600-unit square: regions (outer cycle) filled with a <title>, then edges and nodes.
std::string map_svg(const HtmlMap& m) {
  const Eigen::MatrixX2d& uv = *m.uv;
  Eigen::Vector2d lo = uv.colwise().minCoeff(), hi = uv.colwise().maxCoeff();
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y()), size = 600, pad = 8;
  auto pt = [&](int v) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.2f,%.2f", pad + (uv(v, 0) - lo.x()) / span * (size - 2 * pad),
                  size - pad - (uv(v, 1) - lo.y()) / span * (size - 2 * pad));
    return std::string(buf);
  };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 600 600\" class=\"map\">\n";
  for (const GraphRegion& r : m.graph->regions) {
    if (r.cycles.empty()) continue;
    const std::string name = m.table->name_of(r.label);
    s += "<polygon class=\"region\" data-name=\"" + io::xml_escape(name) + "\" fill=\"" + hex_colour(m.table->find(r.label)) +
         "\" points=\"";
    for (int v : r.cycles[0]) s += pt(v) + " ";
    s += "\"><title>" + io::xml_escape(name) + "</title></polygon>\n";
  }
  for (const GraphEdge& e : m.graph->edges) {
    if (e.vertices.size() < 2) continue;
    s += "<polyline class=\"edge\" points=\"";
    for (int v : e.vertices) s += pt(v) + " ";
    s += "\"/>\n";
  }
  for (const GraphNode& n : m.graph->nodes) {
    const std::string p = pt(n.vertex);
    const size_t comma = p.find(',');
    s += "<circle class=\"node\" cx=\"" + p.substr(0, comma) + "\" cy=\"" + p.substr(comma + 1) + "\" r=\"2.2\"/>\n";
  }
  return s + "</svg>\n";
}

std::string cell(const json& v) {
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  if (v.is_string()) return io::xml_escape(v.get<std::string>());
  return io::xml_escape(v.dump());
}

// A JSON object as tables: scalar members as name/value rows, arrays of objects as their own tables, the rest in a
// collapsed <details> as JSON.
std::string json_tables(const std::string& heading, const json& j) {
  std::string s = "<section><h2>" + io::xml_escape(heading) + "</h2>\n<table class=\"kv\">\n";
  std::string rest;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const json& v = it.value();
    if (v.is_primitive()) {
      s += "<tr><th>" + io::xml_escape(it.key()) + "</th><td>" + cell(v) + "</td></tr>\n";
    } else if (v.is_array() && !v.empty() && v[0].is_object()) {
      rest += "<h3>" + io::xml_escape(it.key()) + "</h3>\n<table class=\"rows\"><tr>";
      std::vector<std::string> cols;
      for (auto c = v[0].begin(); c != v[0].end(); ++c) cols.push_back(c.key()), rest += "<th>" + io::xml_escape(c.key()) + "</th>";
      rest += "</tr>\n";
      for (const json& row : v) {
        rest += "<tr>";
        for (const auto& c : cols) rest += "<td>" + (row.contains(c) ? cell(row[c]) : "") + "</td>";
        rest += "</tr>\n";
      }
      rest += "</table>\n";
    } else {
      rest += "<details><summary>" + io::xml_escape(it.key()) + "</summary><pre>" + io::xml_escape(v.dump(2)) +
              "</pre></details>\n";
    }
  }
  return s + "</table>\n" + rest + "</section>\n";
}

const char* kStyle = R"(<style>
body{font-family:system-ui,sans-serif;margin:16px;color:#222}
h1{font-size:20px} h2{font-size:17px;margin-top:24px} h3{font-size:14px}
#view{display:flex;gap:12px;align-items:flex-start;flex-wrap:wrap}
#glwrap{width:720px;height:480px;flex:none;border:1px solid #ccc} #gl{width:100%;height:100%}
#controls button{margin:2px}
.maps{display:flex;gap:16px;flex-wrap:wrap}
.maps figure{margin:0} svg.map{width:420px;height:420px;border:1px solid #ddd}
.region{stroke:#fff;stroke-width:0.4} .region:hover{stroke:#000;stroke-width:1.6}
.edge{fill:none;stroke:#222;stroke-width:0.7} .node{fill:#111}
table{border-collapse:collapse;font-size:13px} td,th{border:1px solid #ddd;padding:2px 6px;text-align:left}
#hover{font-weight:bold;min-height:1.2em} #nov{padding:12px;border:1px dashed #c66;color:#933;max-width:700px}
</style>)";

}  // namespace

std::string find_niivue_bundle() {
  std::error_code ec;
  if (const char* env = std::getenv("GCMAP_NIIVUE"); env && *env) return fs::is_regular_file(env, ec) ? env : "";
  for (const char* p : {GCMAP_NIIVUE_SOURCE_BUNDLE, GCMAP_NIIVUE_INSTALLED_BUNDLE})
    if (*p && fs::is_regular_file(p, ec)) return p;
  return "";
}

std::string html_page(const HtmlPage& page, const std::string& bundle_path) {
  std::string bundle;
  std::string why_no_3d;
  if (bundle_path.empty()) {
    why_no_3d = "the Niivue viewer bundle was not found (install node and npm, then run 'make deps', which runs "
                "'npm ci' in web/; or set GCMAP_NIIVUE to niivue.umd.js)";
  } else {
    try {
      bundle = io::read_file_bytes(bundle_path);
    } catch (const IoError& e) {
      why_no_3d = std::string("the Niivue viewer bundle could not be read: ") + e.what();
    }
  }
  if (bundle.find("</script") != std::string::npos) {
    why_no_3d = bundle_path + " contains '</script' and cannot be inlined";
    bundle.clear();
  }
  std::string s = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + io::xml_escape(page.title) +
                  "</title>\n" + kStyle + "</head><body>\n<h1>" + io::xml_escape(page.title) + "</h1>\n";
  s += "<div id=\"status\">" + std::string(why_no_3d.empty() && !page.surfaces.empty() ? "loading" : "static") + "</div>\n";
  if (!page.surfaces.empty()) {
    s += "<section><h2>3D view</h2>\n";
    if (!why_no_3d.empty()) {
      s += "<div id=\"nov\">No 3D view: " + io::xml_escape(why_no_3d) + ".</div>\n";
    } else {
      s += "<div id=\"view\"><div id=\"glwrap\"><canvas id=\"gl\"></canvas></div><div id=\"controls\"></div></div>\n";
    }
    s += "</section>\n";
  }
  if (!page.maps.empty()) {
    s += "<section><h2>Planar maps</h2><div id=\"hover\">&nbsp;</div><div class=\"maps\">\n";
    for (const HtmlMap& m : page.maps)
      s += "<figure>" + map_svg(m) + "<figcaption>" + io::xml_escape(m.title) + "</figcaption></figure>\n";
    s += "</div></section>\n";
  }
  for (const auto& [heading, j] : page.tables) s += json_tables(heading, j);
  // Hover names on the maps (the SVG <title> gives the browser's tooltip too).
  s += "<script>for(const p of document.querySelectorAll('.region'))p.addEventListener('mouseenter',()=>{"
       "document.getElementById('hover').textContent=p.dataset.name;});</script>\n";
  if (why_no_3d.empty() && !page.surfaces.empty()) {
    json meshes = json::array(), menu = json::array();
    for (size_t i = 0; i < page.surfaces.size(); ++i) {
      const HtmlSurface& hs = page.surfaces[i];
      if (!hs.mesh) throw InvalidInputError("html_page: surface '" + hs.name + "' has no mesh");
      json layers = json::array();
      int k = 0;
      for (const auto& [name, labels] : hs.label_layers) {
        if (labels->ids.size() != hs.mesh->num_vertices())
          throw InvalidInputError("html_page: label layer '" + name + "' has " + std::to_string(labels->ids.size()) +
                                  " entries for the " + std::to_string(hs.mesh->num_vertices()) + " vertices of " + hs.name);
        layers.push_back({{"url", data_url(io::serialize_freesurfer_annot(*labels, name))},
                          {"name", "s" + std::to_string(i) + "l" + std::to_string(k) + ".annot"},
                          {"opacity", k == 0 ? 1.0 : 0.0}});
        menu.push_back({{"mesh", i}, {"layer", layers.size() - 1}, {"label", hs.name + ": " + name}});
        ++k;
      }
      for (const auto& [name, values] : hs.overlays) {
        if (values.size() != hs.mesh->num_vertices())
          throw InvalidInputError("html_page: overlay '" + name + "' has the wrong length for " + hs.name);
        double lo = 1e300, hi = -1e300;
        for (double x : values)
          if (std::isfinite(x)) lo = std::min(lo, x), hi = std::max(hi, x);
        if (lo > hi) lo = 0, hi = 1;
        layers.push_back({{"url", data_url(io::serialize_freesurfer_curv(values, hs.mesh->num_faces()))},
                          {"name", "s" + std::to_string(i) + "o" + std::to_string(layers.size()) + ".curv"},
                          {"colormap", "warm"}, {"cal_min", lo}, {"cal_max", hi}, {"opacity", 0.0}});
        menu.push_back({{"mesh", i}, {"layer", layers.size() - 1}, {"label", hs.name + ": " + name}});
      }
      // Niivue's FreeSurfer reader reads a tag word after the faces (real files carry tags there), so the bytes get
      // an empty one: three zero words, which it takes as "no known extension".
      meshes.push_back({{"url", data_url(io::serialize_freesurfer_surface(*hs.mesh) + std::string(12, '\0'))},
                        {"name", "lh.s" + std::to_string(i) + ".white"}, {"layers", layers},
                        {"visible", i == 0}});
      menu.push_back({{"mesh", i}, {"layer", -1}, {"label", "show " + hs.name}});
    }
    s += "<script>\n" + bundle + "\n</script>\n<script>\nconst gcmapMeshes=" + meshes.dump() + ";\nconst gcmapMenu=" +
         menu.dump() + ";\n" + R"JS(
(async () => {
  const status = document.getElementById('status');
  try {
    const nv = new niivue.Niivue({backColor: [1, 1, 1, 1], show3Dcrosshair: false, isColorbar: false});
    await nv.attachTo('gl');
    await nv.loadMeshes(gcmapMeshes);
    nv.setSliceType(nv.sliceTypeRender);
    const controls = document.getElementById('controls');
    for (const m of gcmapMenu) {
      const b = document.createElement('button');
      b.textContent = m.label;
      b.onclick = () => {
        nv.meshes.forEach((mesh, i) => { mesh.visible = (i === m.mesh); });
        if (m.layer >= 0) nv.meshes[m.mesh].layers.forEach((_, j) => nv.setMeshLayerProperty(nv.meshes[m.mesh].id, j, 'opacity', j === m.layer ? 1 : 0));
        nv.updateGLVolume();
      };
      controls.appendChild(b);
      controls.appendChild(document.createElement('br'));
    }
    const r = document.getElementById('gl').getBoundingClientRect();
    status.textContent = 'loaded ' + nv.meshes.length + ' surfaces; canvas ' + [r.left, r.top, r.width, r.height].map(Math.round).join(',');
  } catch (e) {
    status.textContent = 'error: ' + e;
    console.error(e);
  }
})();
</script>
)JS";
  }
  return s + "</body></html>\n";
}

void write_html_page(const std::string& path, const HtmlPage& page) {
  io::write_file_atomic(path, html_page(page, find_niivue_bundle()));
}

}  // namespace gcmap
