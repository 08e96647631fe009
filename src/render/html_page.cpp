#include "gcmap/render/html_page.hpp"

#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <unordered_map>

#include "gcmap/errors.hpp"
#include "gcmap/io/formats.hpp"
#include "gcmap/io/read_file.hpp"
#include "gcmap/io/write_file.hpp"
#include "gcmap/util/text_encoding.hpp"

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

std::string data_url(const std::string& bytes, const std::string& mime = "application/octet-stream") {
  return "data:" + mime + ";base64," + util::base64_encode(bytes);
}

// gzip (RFC 1952) of `bytes`, as the browser's DecompressionStream('gzip') reads it.
std::string gzip(std::string_view bytes) {
  z_stream z{};
  if (deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY) != Z_OK)
    throw IoError("html_page: zlib failed");
  std::string out(deflateBound(&z, bytes.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(bytes.data()));
  z.avail_in = static_cast<uInt>(bytes.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&z, Z_FINISH);
  out.resize(z.total_out);
  deflateEnd(&z);
  if (rc != Z_STREAM_END)
    throw IoError("html_page: zlib failed to compress " + std::to_string(bytes.size()) + " bytes");
  return out;
}

// The binary parts of a page, each stored once (gzip, base64) and referred to by index.
struct Chunks {
  std::vector<std::string> b64;
  std::unordered_map<std::string, int> index;
  int add(std::string bytes) {
    auto [it, fresh] = index.try_emplace(std::move(bytes), static_cast<int>(b64.size()));
    if (fresh) b64.push_back(util::base64_encode(gzip(it->first)));
    return it->second;
  }
};

std::string hex_colour(const LabelEntry* e) {
  char buf[8];
  if (!e) return "#cccccc";
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", e->r, e->g, e->b);
  return buf;
}

// The map as SVG in a 600-unit square: regions (outer cycle) filled with a <title>, then edges and nodes.
std::string map_svg(const HtmlMap& m) {
  if (!m.uv || !m.graph || !m.table)
    throw InvalidInputError("html_page: map '" + m.title + "' lacks its coordinates, graph or table");
  const Eigen::MatrixX2d& uv = *m.uv;
  const long n = uv.rows();
  auto fits = [n](int v) { return v >= 0 && v < n; };
  bool ok = n > 0;
  for (const GraphRegion& r : m.graph->regions)
    for (const auto& c : r.cycles)
      for (int v : c) ok = ok && fits(v);
  for (const GraphEdge& e : m.graph->edges)
    for (int v : e.vertices) ok = ok && fits(v);
  for (const GraphNode& nd : m.graph->nodes) ok = ok && fits(nd.vertex);
  if (!ok)
    throw InvalidInputError("html_page: the graph of map '" + m.title + "' names vertices beyond its " +
                            std::to_string(n) + " coordinates");
  Eigen::Vector2d lo = uv.colwise().minCoeff(), hi = uv.colwise().maxCoeff();
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y()), size = 600, pad = 8;
  // The view box fits the map: 600 wide, as high as the map's aspect asks (a disk: square; an image: its
  // rectangle).
  const double height = std::round(2 * pad + (hi.y() - lo.y()) / span * (size - 2 * pad));
  auto pt = [&](int v) {
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.2f,%.2f", pad + (uv(v, 0) - lo.x()) / span * (size - 2 * pad),
                  m.y_down ? pad + (uv(v, 1) - lo.y()) / span * (size - 2 * pad)
                           : height - pad - (uv(v, 1) - lo.y()) / span * (size - 2 * pad));
    return std::string(buf);
  };
  std::string s = "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 600 " +
                  std::to_string(static_cast<int>(height)) + "\" class=\"map\">\n";
  for (const GraphRegion& r : m.graph->regions) {
    if (r.cycles.empty()) continue;
    const std::string name = m.table->name_of(r.label);
    s += "<polygon class=\"region\" data-name=\"" + util::xml_escape(name) + "\" fill=\"" +
         hex_colour(m.table->find(r.label)) + "\" points=\"";
    for (int v : r.cycles[0]) s += pt(v) + " ";
    s += "\"><title>" + util::xml_escape(name) + "</title></polygon>\n";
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
    s += "<circle class=\"node\" cx=\"" + p.substr(0, comma) + "\" cy=\"" + p.substr(comma + 1) +
         "\" r=\"2.2\"/>\n";
  }
  return s + "</svg>\n";
}

std::string cell(const json& v) {
  if (v.is_number_float()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v.get<double>());
    return buf;
  }
  if (v.is_string()) return util::xml_escape(v.get<std::string>());
  return util::xml_escape(v.dump());
}

// A JSON object as tables: scalar members as name/value rows, arrays of objects as their own tables, the rest
// in a collapsed <details> as JSON.
std::string json_tables(const std::string& heading, const json& j) {
  std::string s = "<section><h2>" + util::xml_escape(heading) + "</h2>\n<table class=\"kv\">\n";
  std::string rest;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const json& v = it.value();
    if (v.is_primitive()) {
      s += "<tr><th>" + util::xml_escape(it.key()) + "</th><td>" + cell(v) + "</td></tr>\n";
    } else if (v.is_array() && !v.empty() && v[0].is_object()) {
      rest += "<h3>" + util::xml_escape(it.key()) + "</h3>\n<table class=\"rows\"><tr>";
      std::vector<std::string> cols;
      // Columns of the first row, the naming one first (JSON objects keep their keys sorted).
      for (const char* first : {"subject", "method", "name", "region"})
        if (v[0].contains(first)) cols.push_back(first);
      for (auto c = v[0].begin(); c != v[0].end(); ++c)
        if (std::find(cols.begin(), cols.end(), c.key()) == cols.end()) cols.push_back(c.key());
      for (const auto& c : cols) rest += "<th>" + util::xml_escape(c) + "</th>";
      rest += "</tr>\n";
      for (const json& row : v) {
        rest += "<tr>";
        for (const auto& c : cols) rest += "<td>" + (row.contains(c) ? cell(row[c]) : "") + "</td>";
        rest += "</tr>\n";
      }
      rest += "</table>\n";
    } else {
      rest += "<details><summary>" + util::xml_escape(it.key()) + "</summary><pre>" +
              util::xml_escape(v.dump(2)) + "</pre></details>\n";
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
.maps figure{margin:0} svg.map{width:420px;height:auto;border:1px solid #ddd}
.frames img{max-width:720px;border:1px solid #ccc;display:block} .stills{display:flex;gap:16px;flex-wrap:wrap}
.stills img{max-width:460px;border:1px solid #ddd;display:block} p.note{max-width:900px}
.region{stroke:#fff;stroke-width:0.4} .region:hover{stroke:#000;stroke-width:1.6}
.edge{fill:none;stroke:#222;stroke-width:0.7} .node{fill:#111}
table{border-collapse:collapse;font-size:13px} td,th{border:1px solid #ddd;padding:2px 6px;text-align:left}
#hover{font-weight:bold;min-height:1.2em} #nov{padding:12px;border:1px dashed #c66;color:#933;max-width:700px}
</style>)";

}  // namespace

std::string find_niivue_bundle() {
  std::error_code ec;
  if (const char* env = std::getenv("GCMAP_NIIVUE"); env && *env)
    return fs::is_regular_file(env, ec) ? env : "";
  for (const char* p : {GCMAP_NIIVUE_SOURCE_BUNDLE, GCMAP_NIIVUE_INSTALLED_BUNDLE})
    if (*p && fs::is_regular_file(p, ec)) return p;
  return "";
}

std::string html_page(const HtmlPage& page, const std::string& bundle_path) {
  std::string bundle;
  std::string why_no_3d;
  if (bundle_path.empty()) {
    why_no_3d =
        "the Niivue viewer bundle was not found (install node and npm, then run 'make deps', which runs "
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
  std::string s = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" +
                  util::xml_escape(page.title) + "</title>\n" + kStyle + "</head><body>\n<h1>" +
                  util::xml_escape(page.title) + "</h1>\n";
  for (const std::string& n : page.notes) s += "<p class=\"note\">" + util::xml_escape(n) + "</p>\n";
  s += "<div id=\"status\">" +
       std::string(why_no_3d.empty() && !page.surfaces.empty() ? "loading" : "static") + "</div>\n";
  if (!page.surfaces.empty()) {
    s += "<section><h2>3D view</h2>\n";
    if (!why_no_3d.empty()) {
      s += "<div id=\"nov\">No 3D view: " + util::xml_escape(why_no_3d) + ".</div>\n";
    } else {
      s += "<div id=\"view\"><div id=\"glwrap\"><canvas id=\"gl\"></canvas></div><div "
           "id=\"controls\"></div></div>\n";
    }
    s += "</section>\n";
  }
  for (size_t k = 0; k < page.frames.size(); ++k) {
    // The frames as data URLs in a script array; the slider swaps the picture's source.
    const HtmlFrames& fr = page.frames[k];
    if (fr.images.empty()) continue;
    if (fr.captions.size() != fr.images.size())
      throw InvalidInputError("html_page: '" + fr.title + "' has " + std::to_string(fr.images.size()) +
                              " frames and " + std::to_string(fr.captions.size()) + " captions");
    const std::string id = std::to_string(k);
    json urls = json::array();
    for (const std::string& im : fr.images) urls.push_back(data_url(im, fr.mime));
    s += "<section class=\"frames\"><h2>" + util::xml_escape(fr.title) +
         "</h2>\n<input type=\"range\" id=\"slider" + id + "\" min=\"0\" max=\"" +
         std::to_string(fr.images.size() - 1) + "\" value=\"0\" style=\"width:600px\"> <span id=\"frameinfo" +
         id + "\"></span>\n<img id=\"frame" + id + "\" alt=\"" + util::xml_escape(fr.title) +
         "\">\n</section>\n<script>\n(() => {\n" + "const urls=" + urls.dump() +
         ", captions=" + json(fr.captions).dump() + ";\nconst slider=document.getElementById('slider" + id +
         "'), img=document.getElementById('frame" + id + "'), info=document.getElementById('frameinfo" + id +
         "');\n" + R"JS(
const show = () => {
  const i = Number(slider.value);
  img.src = urls[i];
  img.dataset.index = i;
  info.textContent = 'frame ' + i + ' of ' + urls.length + ', ' + captions[i];
};
img.addEventListener('load', () => {
  const r = img.getBoundingClientRect();
  info.dataset.rect = [r.left + window.scrollX, r.top + window.scrollY, r.width, r.height].map(Math.round).join(',');
});
slider.addEventListener('input', show);
const m = /frame=(\d+)/.exec(location.hash);
if (m) { slider.value = Math.min(Number(m[1]), urls.length - 1); slider.dispatchEvent(new Event('input')); } else show();
})();
</script>
)JS";
  }
  if (!page.images.empty()) {
    s += "<section><div class=\"stills\">\n";
    for (const HtmlImage& im : page.images)
      s += "<figure><img src=\"" + data_url(im.bytes, im.mime) + "\" alt=\"" + util::xml_escape(im.title) +
           "\"><figcaption>" + util::xml_escape(im.title) + "</figcaption></figure>\n";
    s += "</div></section>\n";
  }
  if (!page.maps.empty()) {
    s += "<section><h2>Planar maps</h2><div id=\"hover\">&nbsp;</div><div class=\"maps\">\n";
    for (const HtmlMap& m : page.maps)
      s += "<figure>" + map_svg(m) + "<figcaption>" + util::xml_escape(m.title) + "</figcaption></figure>\n";
    s += "</div></section>\n";
  }
  for (const auto& [heading, j] : page.tables) s += json_tables(heading, j);
  // Hover names on the maps (the SVG <title> gives the browser's tooltip too).
  s += "<script>for(const p of document.querySelectorAll('.region'))p.addEventListener('mouseenter',()=>{"
       "document.getElementById('hover').textContent=p.dataset.name;});</script>\n";
  if (why_no_3d.empty() && !page.surfaces.empty()) {
    json meshes = json::array(), menu = json::array();
    Chunks chunks;
    for (size_t i = 0; i < page.surfaces.size(); ++i) {
      const HtmlSurface& hs = page.surfaces[i];
      if (!hs.mesh) throw InvalidInputError("html_page: surface '" + hs.name + "' has no mesh");
      json layers = json::array();
      int k = 0;
      for (const auto& [name, labels] : hs.label_layers) {
        if (labels->ids.size() != hs.mesh->num_vertices())
          throw InvalidInputError("html_page: label layer '" + name + "' has " +
                                  std::to_string(labels->ids.size()) + " entries for the " +
                                  std::to_string(hs.mesh->num_vertices()) + " vertices of " + hs.name);
        // Niivue wants a colour-table entry for every vertex: unlabelled vertices (cut away, unmapped) get a
        // grey one.
        Labels shown = *labels;
        if ((shown.ids.array() == kUnlabeled).any()) {
          int spare = 0;
          for (const LabelEntry& e : shown.table.entries) spare = std::max(spare, e.id + 1);
          for (int v = 0; v < shown.ids.size(); ++v)
            if (shown.ids[v] == kUnlabeled) shown.ids[v] = spare;
          shown.table.entries.push_back({spare, "unlabelled", 225, 225, 225, 255});
        }
        layers.push_back({{"parts", {chunks.add(io::serialize_freesurfer_annot(shown, name))}},
                          {"name", "s" + std::to_string(i) + "l" + std::to_string(k) + ".annot"},
                          {"opacity", k == 0 ? 1.0 : 0.0},
                          {"showLegend", i == 0 && k == 0}});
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
        layers.push_back(
            {{"parts", {chunks.add(io::serialize_freesurfer_curv(values, hs.mesh->num_faces()))}},
             {"name", "s" + std::to_string(i) + "o" + std::to_string(layers.size()) + ".curv"},
             {"colormap", "warm"},
             {"cal_min", lo},
             {"cal_max", hi},
             {"opacity", 0.0}});
        menu.push_back({{"mesh", i}, {"layer", layers.size() - 1}, {"label", hs.name + ": " + name}});
      }
      // Niivue's FreeSurfer reader reads a tag word after the faces (real files carry tags there), so the
      // bytes get an empty one: three zero words, which it takes as "no known extension". Header and
      // positions, faces (shared by surfaces with the same faces), tag words: three parts.
      const std::string fs_bytes = io::serialize_freesurfer_surface(*hs.mesh);
      const size_t faces_at = fs_bytes.size() - 12 * static_cast<size_t>(hs.mesh->num_faces());
      meshes.push_back({{"parts",
                         {chunks.add(fs_bytes.substr(0, faces_at)), chunks.add(fs_bytes.substr(faces_at)),
                          chunks.add(std::string(12, '\0'))}},
                        {"name", "lh.s" + std::to_string(i) + ".white"},
                        {"layers", layers},
                        {"visible", i == 0}});
      menu.push_back({{"mesh", i}, {"layer", -1}, {"label", "show " + hs.name}});
    }
    s += "<script>\n" + bundle + "\n</script>\n<script>\nconst gcmapChunks=" + json(chunks.b64).dump() +
         ";\nconst gcmapMeshes=" + meshes.dump() + ";\nconst gcmapMenu=" + menu.dump() + ";\n" + R"JS(
(async () => {
  const status = document.getElementById('status');
  try {
    // Every part inflated once (gzip), then each file a blob of its parts.
    if (typeof DecompressionStream === 'undefined') throw new Error('this browser has no DecompressionStream (gzip)');
    const inflate = async (b64) => {
      const bin = atob(b64), u = new Uint8Array(bin.length);
      for (let i = 0; i < bin.length; ++i) u[i] = bin.charCodeAt(i);
      return new Response(new Blob([u]).stream().pipeThrough(new DecompressionStream('gzip'))).arrayBuffer();
    };
    const parts = await Promise.all(gcmapChunks.map(inflate));
    const blobUrl = (ids) => URL.createObjectURL(new Blob(ids.map((i) => parts[i])));
    for (const m of gcmapMeshes) {
      m.url = blobUrl(m.parts); delete m.parts;
      for (const l of m.layers) { l.url = blobUrl(l.parts); delete l.parts; }
    }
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
        nv.meshes.forEach((mesh, i) => mesh.layers.forEach((l) => { l.showLegend = false; }));
        if (m.layer >= 0) {
          nv.meshes[m.mesh].layers[m.layer].showLegend = true;
          nv.meshes[m.mesh].layers.forEach((_, j) => nv.setMeshLayerProperty(nv.meshes[m.mesh].id, j, 'opacity', j === m.layer ? 1 : 0));
        }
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
