// Every shipped file of a supported kind reads correctly (counts, topology, label sets, cross-checks).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <set>

#include "gcmap/io/io.hpp"
#include "gcmap/mesh/topology.hpp"
#include "gcmap/mesh/validate.hpp"
#include "test_support.hpp"

using namespace gcmap;
namespace fs = std::filesystem;

namespace {
int used_labels(const Labels& l) {
  return static_cast<int>(std::set<int>(l.ids.data(), l.ids.data() + l.ids.size()).size());
}

void expect_closed_genus0(const Mesh& m, const std::string& what) {
  Mesh c = m;
  const auto r = validate_and_repair(c);
  EXPECT_TRUE(r.findings.empty()) << what << ": " << r.findings[0].message;
  const Topology t(c);
  EXPECT_EQ(t.euler_characteristic(), 2) << what;
  EXPECT_TRUE(t.boundary_loops().empty()) << what;
}
}  // namespace

TEST(RealData, FreeSurferSurfaces) {
  GCMAP_DATA_OR_SKIP(root);
  for (const char* n : {"lh.white", "lh.pial", "lh.inflated", "lh.sphere", "lh.sphere.reg", "lh.orig"}) {
    const auto s = io::read_surface(root + "/fsaverage5/surf/" + n);
    EXPECT_EQ(s.mesh.num_vertices(), 10242) << n;
    EXPECT_EQ(s.mesh.num_faces(), 20480) << n;
    expect_closed_genus0(s.mesh, n);
  }
  for (const char* n : {"lh.white", "lh.pial"}) {
    const auto s = io::read_surface(root + "/fsaverage3/surf/" + n);
    EXPECT_EQ(s.mesh.num_vertices(), 642);
    EXPECT_EQ(s.mesh.num_faces(), 1280);
    expect_closed_genus0(s.mesh, n);
  }
  // The sphere really is a sphere of radius 100.
  const auto sphere = io::read_surface(root + "/fsaverage5/surf/lh.sphere").mesh;
  EXPECT_NEAR(sphere.V.rowwise().norm().mean(), 100.0, 0.5);
}

TEST(RealData, CurvAndAsciiLabel) {
  GCMAP_DATA_OR_SKIP(root);
  const Eigen::VectorXd t = io::read_values(root + "/fsaverage3/surf/lh.thickness", 642);
  EXPECT_GT(t.maxCoeff(), 1.0);
  EXPECT_GT(t.minCoeff(), -0.01);  // FreeSurfer thickness has tiny negative values
  const io::SurfaceLabel l = io::read_freesurfer_label(root + "/fsaverage3/label/lh.cortex.label");
  EXPECT_EQ(l.vertices.size(), 578);
  EXPECT_EQ(l.vertices[0], 35);
  EXPECT_GE(l.vertices.minCoeff(), 0);
  EXPECT_LT(l.vertices.maxCoeff(), 642);
}

TEST(RealData, AllAnnotations) {
  GCMAP_DATA_OR_SKIP(root);
  const std::map<std::string, int> expected_used = {
      {"lh.aparc_mics.annot", 36},         {"lh.aparc-a2009s_mics.annot", 75},
      {"lh.economo_mics.annot", 44},       {"lh.glasser-360_mics.annot", 181},
      {"lh.schaefer-100_mics.annot", 51},  {"lh.schaefer-200_mics.annot", 101},
      {"lh.schaefer-400_mics.annot", 201}, {"lh.vosdewael-100_mics.annot", 51}};
  int seen = 0;
  for (const auto& e : fs::directory_iterator(root + "/fsaverage5/label")) {
    const std::string n = e.path().filename().string();
    if (e.path().extension() != ".annot") continue;
    ++seen;
    const Labels l = io::read_labels(e.path().string(), 10242);
    ASSERT_TRUE(expected_used.count(n)) << n;
    EXPECT_EQ(used_labels(l), expected_used.at(n)) << n;
    EXPECT_EQ((l.ids.array() == kUnlabeled).count(), 0) << n;
  }
  EXPECT_EQ(seen, 8);
  // Desikan-Killiany names.
  const Labels dk = io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot");
  ASSERT_NE(dk.table.find("precentral"), nullptr);
  EXPECT_EQ(dk.table.find(0)->name, "unknown");
}

TEST(RealData, AnnotAgreesWithEnigmaCsv) {
  GCMAP_DATA_OR_SKIP(root);
  const Labels dk = io::read_labels(root + "/fsaverage5/label/lh.aparc_mics.annot");
  const Labels csv = io::read_labels(root + "/enigma_toolbox/parcellations/aparc_fsa5.csv");
  ASSERT_EQ(csv.ids.size(), 20484);  // left then right hemisphere
  // Same partition of the left hemisphere's vertices (the two number the regions differently).
  std::map<int, int> a2b;
  int mismatches = 0;
  for (int v = 0; v < 10242; ++v) {
    auto [it, fresh] = a2b.emplace(dk.ids[v], csv.ids[v]);
    if (!fresh && it->second != csv.ids[v]) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0);
  std::set<int> targets;
  for (auto [a, b] : a2b) targets.insert(b);
  EXPECT_EQ(targets.size(), a2b.size());  // a bijection of label numbers
  EXPECT_EQ(io::read_values(root + "/enigma_toolbox/surfaces/fsa5_lh_mask.csv", 10242).size(), 10242);
}

TEST(RealData, GiftiSurfacesAndLabels) {
  GCMAP_DATA_OR_SKIP(root);
  for (const auto& e : fs::directory_iterator(root + "/fsLR-32k/surfaces")) {
    const auto s = io::read_surface(e.path().string());
    EXPECT_EQ(s.mesh.num_vertices(), 32492) << e.path();
    EXPECT_EQ(s.mesh.num_faces(), 64980) << e.path();
    expect_closed_genus0(s.mesh, e.path().string());
  }
  const std::map<std::string, int> used = {
      {"aparc-a2009s_conte69_lh.label.gii", 76}, {"aparc-aseg_conte69_lh.label.gii", 36},
      {"economo_conte69_lh.label.gii", 44},      {"glasser-360_conte69_lh.label.gii", 181},
      {"schaefer-100_conte69_lh.label.gii", 51}, {"schaefer-400_conte69_lh.label.gii", 201}};
  int seen = 0;
  for (const auto& e : fs::directory_iterator(root + "/fsLR-32k/parcellations")) {
    const std::string n = e.path().filename().string();
    if (n.size() < 10 || n.substr(n.size() - 10) != ".label.gii") continue;
    ++seen;
    const Labels l = io::read_labels(e.path().string(), 32492);
    EXPECT_EQ(used_labels(l), used.at(n)) << n;
  }
  EXPECT_EQ(seen, 6);
  // Declared NIFTI_INTENT_NORMAL, float data, one table entry: still read as labels, unnamed ids completed.
  const Labels destrieux =
      io::read_labels(root + "/fsLR-32k/parcellations/aparc-a2009s_conte69_lh.label.gii");
  EXPECT_EQ(destrieux.table.find(0)->name, "???");
  EXPECT_EQ(destrieux.table.entries.size(), 76u);
  // CSV twin of the same labels.
  const Labels csv = io::read_labels(root + "/fsLR-32k/parcellations/aparc-a2009s_conte69_lh.csv");
  ASSERT_EQ(csv.ids.size(), 32492);
  for (const auto& e : fs::directory_iterator(root + "/enigma_toolbox/surfaces")) {
    if (e.path().extension() != ".gii") continue;
    const auto s = io::read_surface(e.path().string());
    expect_closed_genus0(s.mesh, e.path().string());
  }
}

TEST(RealData, FaceAndNoseMeshes) {
  GCMAP_DATA_OR_SKIP(root);
  const auto james = io::read_surface(root + "/faces_menpo3d/james.obj");
  EXPECT_EQ(james.mesh.num_vertices(), 6393);
  EXPECT_EQ(james.mesh.num_faces(), 12228);
  EXPECT_EQ(james.uv.rows(), 6393);
  EXPECT_GE(james.uv.minCoeff(), 0.0);
  EXPECT_LE(james.uv.maxCoeff(), 1.0);
  const auto tmpl = io::read_surface(root + "/faces_menpo3d/template.ply");
  EXPECT_EQ(tmpl.mesh.num_vertices(), 53349);
  EXPECT_EQ(tmpl.mesh.num_faces(), 106111);
  EXPECT_EQ(tmpl.colors.rows(), 53349);
  Mesh t = tmpl.mesh;
  validate_and_repair(t);
  const Topology tt(t);
  EXPECT_EQ(tt.euler_characteristic(), 0);
  EXPECT_EQ(tt.boundary_loops().size(), 2u);
  const auto nose = io::read_surface(root + "/nose_morpho/converted/shortnose.mesh.ply");
  EXPECT_EQ(nose.mesh.num_vertices(), 12100);
  EXPECT_EQ(nose.mesh.num_faces(), 23684);
  Mesh n = nose.mesh;
  validate_and_repair(n);
  EXPECT_EQ(Topology(n).boundary_loops().size(), 3u);
}
