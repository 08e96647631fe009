// gcmap._gcmap: face morphs (as gcmap morph) and image morphs (as gcmap morph-image), frames on demand.
#include "bindings.hpp"
#include "gcmap/errors.hpp"
#include "gcmap/io/image_landmarks.hpp"
#include "gcmap/morph/face_morph_output.hpp"
#include "gcmap/morph/image_io.hpp"
#include "gcmap/morph/morph_surfaces.hpp"
#include "gcmap/morph/register_face_pair.hpp"
#include "gcmap/morph/register_image_pair.hpp"

namespace gcmap::python {
namespace {

// numpy uint8 (h, w, 3) → RgbImage (one copy into the library's row-major layout).
RgbImage rgb_from_array(py::handle x, const std::string& what) {
  py::array a = py::array::ensure(x);
  if (!a || a.ndim() != 3 || a.shape(2) != 3 || !a.dtype().is(py::dtype::of<std::uint8_t>()))
    throw InvalidInputError(what + ": expected a uint8 array of shape (height, width, 3) or a path");
  auto c = py::array_t<std::uint8_t, py::array::c_style>::ensure(a);
  RgbImage im(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::copy(c.data(), c.data() + im.pixels.size(), im.pixels.begin());
  return im;
}

// RgbImage → numpy uint8 (h, w, 3) owning the moved pixels (no copy).
py::array rgb_to_array(RgbImage&& im) {
  auto* v = new std::vector<std::uint8_t>(std::move(im.pixels));
  py::capsule owner(v, [](void* p) { delete static_cast<std::vector<std::uint8_t>*>(p); });
  return py::array_t<std::uint8_t>(
      {static_cast<py::ssize_t>(im.height), static_cast<py::ssize_t>(im.width), py::ssize_t{3}}, v->data(),
      owner);
}

RgbImage image_arg(py::handle x, const std::string& what, std::string& name) {
  if (auto p = path_of(x)) {
    name = *p;
    return morph::read_image(*p);
  }
  name = what;
  return rgb_from_array(x, what);
}

io::ImageLandmarks landmarks_arg(py::handle x, const std::string& what, std::string& name) {
  if (auto p = path_of(x)) {
    name = *p;
    return io::read_image_landmarks(*p);
  }
  name = what;
  Eigen::MatrixXd m;
  try {
    m = x.cast<Eigen::MatrixXd>();
  } catch (const py::cast_error&) {
    throw InvalidInputError(what + ": expected a (k, 2) float array of x, y pixels or a path");
  }
  if (m.cols() != 2)
    throw InvalidInputError(what + ": expected a (k, 2) float array, got " + std::to_string(m.cols()) +
                            " columns");
  io::ImageLandmarks landmarks;
  landmarks.points = m;
  return landmarks;
}

morph::LabelImage labels_arg(py::handle x, const std::string& what, std::string& name) {
  if (auto p = path_of(x)) {
    name = *p;
    return morph::read_label_image(*p);
  }
  name = what;
  py::array a = py::array::ensure(x);
  if (a && a.ndim() == 3) return morph::label_image_from_rgb(rgb_from_array(a, what), what);
  if (!a || a.ndim() != 2 || (a.dtype().kind() != 'i' && a.dtype().kind() != 'u'))
    throw InvalidInputError(
        what +
        ": expected an integer array (height, width), a uint8 (height, width, 3) colour image or a path");
  auto c = py::array_t<int, py::array::c_style | py::array::forcecast>::ensure(a);
  return morph::label_image_from_ids(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)),
                                     std::vector<int>(c.data(), c.data() + c.size()), what);
}

// 'gcmap morph-image' without the pictures: the registration kept, frames rendered on demand.
struct ImageMorphResult {
  morph::ImagePairRegistration pair;
  RgbImage a, b;
  json report;
};

void check_t(double t) {
  if (!(t >= 0 && t <= 1)) throw InvalidInputError("t must be between 0 and 1");
}

// 'gcmap morph' from arrays: the target moved onto the source by the landmark similarity (unless align is
// false), both scans made disks with their landmarks inserted, the landmark graph built on both, registered;
// frames are the source's vertices (fill patches left out) moved along t, the last one on the target.
struct FaceMorphResult {
  Correspondence correspondence;  // source input vertex -> target input face and barycentric weights
  Eigen::MatrixX3i faces;         // of every frame
  std::vector<Eigen::MatrixX3d> frames;
  json report;
};

FaceMorphResult morph_faces(const Eigen::MatrixX3d& sv, const Eigen::MatrixX3i& sf,
                            const Eigen::MatrixX3d& sl, const Eigen::MatrixX3d& tv,
                            const Eigen::MatrixX3i& tf, const Eigen::MatrixX3d& tl, const std::string& graph,
                            int frames, bool align, const std::string& method, double max_distance,
                            const std::string& interpolation) {
  morph::FaceFrameOptions frame_options;  // checked before the registration, as the CLI does
  frame_options.frames = frames, frame_options.interpolation = interpolation;
  frame_options.validate();
  morph::FacePairOptions o;
  o.graph = graph;
  o.method = parse_registration_method(method);
  o.max_distance = max_distance;
  o.align = align;
  morph::FaceInput a, b;
  a.mesh = make_mesh(sv, sf), a.landmarks = sl, a.name = "source", a.landmarks_name = "source landmarks";
  b.mesh = make_mesh(tv, tf), b.landmarks = tl, b.name = "target", b.landmarks_name = "target landmarks";
  const morph::FacePairRegistration r = morph::register_face_pair(a, b, o);
  FaceMorphResult out;
  out.faces = r.output_mesh.mesh.F;
  out.report = r.report;
  out.frames = morph::face_frame_positions(r, frames, interpolation, &out.report["interpolation"]);
  out.correspondence = r.correspondence;  // weights are read in the aligned target
  return out;
}

}  // namespace

void bind_morph(py::module_& m) {
  py::class_<FaceMorphResult>(m, "FaceMorph",
                              "A landmark-graph registration of two disk-like surfaces and its morph.")
      .def_readonly("correspondence", &FaceMorphResult::correspondence)
      .def_readonly("faces", &FaceMorphResult::faces,
                    "faces of every frame (the source's, fill patches left out)")
      .def_readonly("frames", &FaceMorphResult::frames,
                    "vertex positions per frame (#V×3 each): t = 0 the source, t = 1 on the target")
      .def_property_readonly("report", [](const FaceMorphResult& r) { return to_python(r.report); });
  m.def(
      "morph_faces",
      [](const Eigen::MatrixX3d& sv, const Eigen::MatrixX3i& sf, const Eigen::MatrixX3d& sl,
         const Eigen::MatrixX3d& tv, const Eigen::MatrixX3i& tf, const Eigen::MatrixX3d& tl,
         const std::string& graph, int frames, bool align, const std::string& method, double max_distance,
         const std::string& interpolation) {
        py::gil_scoped_release release;
        return morph_faces(sv, sf, sl, tv, tf, tl, graph, frames, align, method, max_distance, interpolation);
      },
      py::arg("source_vertices"), py::arg("source_faces"), py::arg("source_landmarks"),
      py::arg("target_vertices"), py::arg("target_faces"), py::arg("target_landmarks"), py::arg("graph") = "",
      py::arg("frames") = 20, py::arg("align") = true, py::arg("method") = "intrinsic",
      py::arg("max_distance") = 0.0, py::arg("interpolation") = "linear",
      "As 'gcmap morph' without colours and pictures (morph::register_face_pair, the same pipeline): graph "
      "'' "
      "(ibug68 for 68 landmarks, else auto), 'ibug68', 'auto' or a JSON graph file; method 'intrinsic', "
      "'uniform' or "
      "'disk'; max_distance: how far a landmark may lie from its surface (0: 5% of the surface's size); "
      "interpolation of the frames 'linear' or 'arap' (morph::face_frame_positions, as --interpolation).");

  py::class_<ImageMorphResult>(m, "ImageMorph",
                               "Two images registered through their feature graphs, frames on demand.")
      .def_property_readonly(
          "report", [](const ImageMorphResult& r) { return to_python(r.report); },
          "the registration diagnostics as gcmap morph-image's report.json (no frames, no total time)")
      .def_property_readonly("width", [](const ImageMorphResult& r) { return r.a.width; })
      .def_property_readonly("height", [](const ImageMorphResult& r) { return r.a.height; })
      .def_property_readonly(
          "faces",
          [](const ImageMorphResult& r) -> const Eigen::MatrixX3i& {
            return r.pair.registration.a.image.mesh.F;
          },
          py::return_value_policy::reference_internal, "A's mesh (#F×3)")
      .def_property_readonly(
          "vertices",
          [](const ImageMorphResult& r) -> Eigen::MatrixX2d {
            return r.pair.registration.a.image.mesh.V.leftCols<2>();
          },
          "A's mesh vertices in A's pixels (#V×2)")
      .def_property_readonly(
          "warped",
          [](const ImageMorphResult& r) -> const Eigen::MatrixX2d& { return r.pair.registration.warped; },
          py::return_value_policy::reference_internal, "A's mesh vertices carried into B's pixels (#V×2)")
      .def_property_readonly(
          "landmarks_a",
          [](const ImageMorphResult& r) -> const Eigen::MatrixX2d& { return r.pair.landmarks_a.points; },
          py::return_value_policy::reference_internal, "landmarks used (#L×2; detected ones for faces)")
      .def_property_readonly(
          "landmarks_b",
          [](const ImageMorphResult& r) -> const Eigen::MatrixX2d& { return r.pair.landmarks_b.points; },
          py::return_value_policy::reference_internal)
      .def(
          "frame",
          [](const ImageMorphResult& r, double t) {
            check_t(t);
            RgbImage f;
            {
              py::gil_scoped_release release;
              f = morph::image_pair_frame(r.pair, r.a, r.b, t);
            }
            return rgb_to_array(std::move(f));
          },
          py::arg("t"),
          "The frame at t in [0, 1], uint8 (height, width, 3) at A's size: t = 0 is A, t = 1 is B.")
      .def(
          "frames",
          [](const ImageMorphResult& r, int count) {
            if (count < 2 || count > 1000)
              throw InvalidInputError("frames: count must be between 2 and 1000");
            std::vector<RgbImage> fs;
            {
              py::gil_scoped_release release;
              for (int i = 0; i < count; ++i)
                fs.push_back(morph::image_pair_frame(r.pair, r.a, r.b, double(i) / (count - 1)));
            }
            py::list out;
            for (auto& f : fs) out.append(rgb_to_array(std::move(f)));
            return out;
          },
          py::arg("count"),
          "`count` frames at t = i / (count - 1), as gcmap morph-image --frames writes them.")
      .def(
          "carry_points",
          [](const ImageMorphResult& r, const Eigen::MatrixXd& p) -> Eigen::MatrixX2d {
            if (p.cols() != 2) throw InvalidInputError("points: expected a (k, 2) array of x, y pixels in A");
            py::gil_scoped_release release;
            return morph::carry_points(r.pair.registration, p);
          },
          py::arg("points_a"),
          "Points of A (pixels, (k, 2)) carried into B's pixels through the registration.");
  m.def(
      "morph_images",
      [](py::object a, py::object b, py::object landmarks_a, py::object landmarks_b, py::object labels_a,
         py::object labels_b, bool detect_faces, int border_points, double max_edge, int edge_points,
         int island_sectors, double boundary_tolerance) {
        const bool by_landmarks = !landmarks_a.is_none() || !landmarks_b.is_none();
        const bool by_labels = !labels_a.is_none() || !labels_b.is_none();
        if (int(by_landmarks) + int(detect_faces) + int(by_labels) != 1)
          throw InvalidInputError(
              "give one of: landmarks_a and landmarks_b, detect_faces, or labels_a and labels_b");
        if (by_landmarks && (landmarks_a.is_none() || landmarks_b.is_none()))
          throw InvalidInputError("landmarks_a and landmarks_b go together");
        if (by_labels && (labels_a.is_none() || labels_b.is_none()))
          throw InvalidInputError("labels_a and labels_b go together");
        using Kind = morph::ImagePairFeatures::Kind;
        morph::ImagePairFeatures f;
        if (by_landmarks) {  // the files before the images, as the CLI
          f.kind = Kind::Landmarks;
          f.landmarks_a = landmarks_arg(landmarks_a, "landmarks_a", f.landmarks_name_a);
          f.landmarks_b = landmarks_arg(landmarks_b, "landmarks_b", f.landmarks_name_b);
        } else if (by_labels) {
          f.kind = Kind::Labels;
          f.labels_a = labels_arg(labels_a, "labels_a", f.labels_name_a);
          f.labels_b = labels_arg(labels_b, "labels_b", f.labels_name_b);
        } else {
          f.kind = Kind::DetectFaces;
        }
        auto r = std::make_unique<ImageMorphResult>();
        r->a = image_arg(a, "a", f.name_a);
        r->b = image_arg(b, "b", f.name_b);
        morph::ImagePairOptions o;
        o.border_points = border_points, o.max_edge = max_edge, o.edge_points = edge_points;
        o.island_sectors = island_sectors, o.boundary_tolerance = boundary_tolerance;
        const std::string name_a = f.name_a, name_b = f.name_b;
        {
          py::gil_scoped_release release;
          r->pair = morph::register_image_pair(r->a, r->b, std::move(f), o);
        }
        r->report = r->pair.report;
        if (path_of(a)) r->report["a"]["file"] = name_a;  // as the CLI's report, for images given by path
        if (path_of(b)) r->report["b"]["file"] = name_b;
        return r;
      },
      py::arg("a"), py::arg("b"), py::kw_only(), py::arg("landmarks_a") = py::none(),
      py::arg("landmarks_b") = py::none(), py::arg("labels_a") = py::none(), py::arg("labels_b") = py::none(),
      py::arg("detect_faces") = false, py::arg("border_points") = 3, py::arg("max_edge") = 0.0,
      py::arg("edge_points") = 3, py::arg("island_sectors") = 6, py::arg("boundary_tolerance") = 1.5,
      "As 'gcmap morph-image' without writing files. a, b: uint8 (h, w, 3) arrays or image paths. Features, "
      "one kind: "
      "landmarks_a/_b ((k, 2) pixels or CSV/JSON files), detect_faces (dlib iBUG-68), or labels_a/_b (label "
      "images: "
      "int (h, w) ids, uint8 (h, w, 3) flat colours, or PNG paths). Returns a gcmap.ImageMorph.");
}
}  // namespace gcmap::python
