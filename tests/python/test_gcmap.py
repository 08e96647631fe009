"""The Python bindings against the CLI on the same inputs (same numbers) and round trips with nibabel.

Real data from ../shared/data (or $GCMAP_DATA): skipped when absent, a failure when GCMAP_REQUIRE_DATA=1.
"""
import json
import os
from pathlib import Path

import numpy as np
import pytest

import gcmap
from conftest import GilProbe, cli

nib = pytest.importorskip("nibabel")


def data_root():
    for d in (os.environ.get("GCMAP_DATA"), os.environ.get("GCMAP_DEFAULT_DATA")):
        if d and Path(d, "fsaverage5").is_dir():
            return Path(d)
    if os.environ.get("GCMAP_REQUIRE_DATA") == "1":
        pytest.fail("GCMAP_REQUIRE_DATA=1 but the real data is missing")
    pytest.skip("real data not found (set GCMAP_DATA)")


def without_seconds(x):
    """A report without its timings (every "seconds", at any depth)."""
    if isinstance(x, dict):
        return {k: without_seconds(v) for k, v in x.items() if k != "seconds"}
    if isinstance(x, list):
        return [without_seconds(v) for v in x]
    return x


def assert_reports_close(x, y, path=""):
    """Two reports with the same keys everywhere; floats equal to 1e-6 relative (solves run in parallel), the rest
    exactly."""
    if isinstance(x, dict):
        assert x.keys() == y.keys(), (path, sorted(set(x) ^ set(y)))
        for k in x:
            assert_reports_close(x[k], y[k], path + "/" + k)
    elif isinstance(x, list):
        assert len(x) == len(y), path
        for i, (u, v) in enumerate(zip(x, y)):
            assert_reports_close(u, v, f"{path}[{i}]")
    elif isinstance(x, float) or isinstance(y, float):
        assert abs(x - y) <= 1e-6 * max(1.0, abs(y)), path
    else:
        assert x == y, path


def without_timings(report):
    """A report without what differs between two runs or two front-ends by nature: times and the input names."""
    r = json.loads(json.dumps(report))
    for k in ("seconds", "source", "target"):
        r.pop(k, None)
    for stage in r.values():
        if isinstance(stage, dict):
            stage.pop("seconds", None)
    return r


@pytest.fixture(scope="module")
def fs5():
    d = data_root() / "fsaverage5"
    v, f = nib.freesurfer.read_geometry(str(d / "surf/lh.white"))
    ids, ctab, names = nib.freesurfer.read_annot(str(d / "label/lh.aparc_mics.annot"))
    return d, v, f, gcmap.labels_from_nibabel_annot(ids, ctab, names)


def test_surface_and_labels_agree_with_nibabel(fs5, tmp_path):
    d, v, f, labels = fs5
    s = gcmap.read_surface(str(d / "surf/lh.white"))
    assert s.vertices.shape == v.shape and s.vertices.dtype == np.float64
    assert s.faces.dtype == np.int32
    np.testing.assert_array_equal(s.vertices, v)
    np.testing.assert_array_equal(s.faces, f)
    ours = gcmap.read_labels(str(d / "label/lh.aparc_mics.annot"))
    np.testing.assert_array_equal(ours.ids, labels.ids)
    assert [n for _, n, _ in ours.table] == [n for _, n, _ in labels.table]
    # Written by gcmap, read by nibabel.
    gcmap.write_surface(str(tmp_path / "lh.copy"), v, f)
    v2, f2 = nib.freesurfer.read_geometry(str(tmp_path / "lh.copy"))
    np.testing.assert_allclose(v2, v, rtol=0, atol=1e-4)  # FreeSurfer stores float32
    np.testing.assert_array_equal(f2, f)
    gcmap.write_labels(str(tmp_path / "lh.copy.annot"), labels)
    ids2, _, names2 = nib.freesurfer.read_annot(str(tmp_path / "lh.copy.annot"))
    names2 = [n.decode() for n in names2]
    assert [names2[i] if i >= 0 else None for i in ids2[:500]] == [labels.name_of(i) if i >= 0 else None for i in labels.ids[:500]]
    # Values: thickness through GIfTI.
    t = v[:, 0] * 0.5 + 1
    gcmap.write_values(str(tmp_path / "t.shape.gii"), t.astype(float))
    g = nib.load(str(tmp_path / "t.shape.gii"))
    np.testing.assert_allclose(g.darrays[0].data, t, rtol=0, atol=1e-5)


def test_gifti_labels_from_nibabel(fs5):
    f = data_root() / "fsLR-32k/parcellations/aparc-aseg_conte69_lh.label.gii"
    labels = gcmap.labels_from_gifti(nib.load(str(f)))
    ours = gcmap.read_labels(str(f))
    np.testing.assert_array_equal(labels.ids, ours.ids)
    named = {i: n for i, n, _ in ours.table}
    assert all(labels.name_of(i) == named[i] for i in np.unique(ours.ids) if i in named)


def test_map_equals_the_cli(fs5, tmp_path):
    d, v, f, labels = fs5
    p = gcmap.prepare(v, f, labels)
    rep = p.report
    assert rep["regions"] > 30
    g = gcmap.atlas_graph(p)
    assert g["statistics"]["regions"] == rep["regions"]
    m = gcmap.map_surface(p, "intrinsic")
    assert m.report["map"]["flipped_faces"] == 0
    assert m.report["map"]["nonconvex_regions"] == 0
    assert m.uv.shape == (m.vertices.shape[0], 2)  # the map may split chords: at least the prepared vertices
    assert m.vertices.shape[0] >= p.vertices.shape[0]
    assert m.input_uv.shape == (v.shape[0], 2)
    cli("map", d / "surf/lh.white", "--labels", d / "label/lh.aparc_mics.annot", "--method", "intrinsic",
        "-o", tmp_path / "m.obj")
    # One report: every key the library's report has is the CLI's, with the same values (timings aside).
    cli_rep = json.loads((tmp_path / "m.json").read_text())

    assert set(m.report) == {"map", "graph", "extra_chords_split", "ok", "prepare", "seconds"}
    for key in m.report:
        assert key in cli_rep, key
        if key != "seconds":
            assert without_seconds(m.report[key]) == without_seconds(cli_rep[key]), key
    ref = np.genfromtxt(tmp_path / "m.input_uv.csv", delimiter=",", skip_header=1)
    np.testing.assert_array_equal(np.isnan(ref), np.isnan(m.input_uv))
    ok = ~np.isnan(ref[:, 0])
    np.testing.assert_allclose(m.input_uv[ok], ref[ok], rtol=0, atol=1e-12)
    with pytest.raises(gcmap.InvalidInputError):
        gcmap.map_surface(p, "conformal")


def test_register_equals_the_cli(fs5, tmp_path):
    d, v, f, labels = fs5
    lr = data_root() / "fsLR-32k"
    surf = lr / "surfaces/fsLR-32k.L.surf.gii"
    annot = lr / "parcellations/aparc-aseg_conte69_lh.label.gii"
    tv, tf = nib.load(str(surf)).agg_data(("pointset", "triangle"))
    tl = gcmap.labels_from_gifti(nib.load(str(annot)))
    reg = gcmap.register(v, f, labels, tv.astype(float), tf, tl)
    assert reg.report["flipped_faces"] == 0
    c = reg.correspondence
    assert c.source_vertices == v.shape[0] and c.target_vertices == tv.shape[0]
    cli("register", d / "surf/lh.white", surf, "--labels-src", d / "label/lh.aparc_mics.annot", "--labels-tgt", annot,
        "-o", tmp_path / "reg")
    ref = gcmap.read_correspondence(str(tmp_path / "reg/correspondence.gcmcorr"))
    np.testing.assert_array_equal(c.corners, ref.corners)
    np.testing.assert_allclose(c.weights, ref.weights, rtol=0, atol=1e-12)
    # One report (register/registration_report.hpp) behind both: every key and value of the CLI's report.json,
    # apart from times and the input names.
    assert_reports_close(without_timings(reg.report), without_timings(json.loads((tmp_path / "reg/report.json").read_text())))
    assert reg.report["comparison"][-1]["method"] == "intrinsic + relaxation"
    # transfer: labels by the dominant corner equal the CLI's transferred.annot; values are the weighted sum.
    moved = c.transfer_labels(tl.ids)
    cli_moved = gcmap.read_labels(str(tmp_path / "reg/transferred.annot"))
    np.testing.assert_array_equal(moved, cli_moved.ids)
    x = c.transfer_values(tv.astype(float))
    ok = c.mapped
    expect = np.einsum("ik,ikj->ij", c.weights[ok], tv.astype(float)[c.corners[ok]])
    np.testing.assert_allclose(x[ok], expect, rtol=0, atol=1e-9)
    assert np.isnan(x[~ok]).all()
    c.save(str(tmp_path / "c.gcmcorr"))
    np.testing.assert_array_equal(gcmap.read_correspondence(str(tmp_path / "c.gcmcorr")).corners, c.corners)


def test_register_with_glasser_constrains_v2_in_parts_as_the_cli(tmp_path):
    # The binding runs register_inputs like the CLI: Glasser's V2, in two pieces on both meshes, is constrained piece by
    # piece, and the report says so in the CLI's words; the correspondence is the CLI's.
    root = data_root()
    s, t = gcmap.read_surface(str(root / "fsaverage5/surf/lh.white")), gcmap.read_surface(str(root / "fsLR-32k/surfaces/fsLR-32k.L.surf.gii"))
    ls = gcmap.read_labels(str(root / "fsaverage5/label/lh.glasser-360_mics.annot"))
    lt = gcmap.read_labels(str(root / "fsLR-32k/parcellations/glasser-360_conte69_lh.label.gii"))
    reg = gcmap.register(s.vertices, s.faces, ls, t.vertices, t.faces, lt)
    assert [p["label"] for p in reg.report["label_parts"]["split"]] == ["V2"]
    assert reg.report["label_matching"]["matched"] == 180 and reg.report["flipped_faces"] == 0
    cli("register", root / "fsaverage5/surf/lh.white", root / "fsLR-32k/surfaces/fsLR-32k.L.surf.gii", "--labels-src",
        root / "fsaverage5/label/lh.glasser-360_mics.annot", "--labels-tgt",
        root / "fsLR-32k/parcellations/glasser-360_conte69_lh.label.gii", "-o", tmp_path / "reg")
    report = json.loads((tmp_path / "reg/report.json").read_text())
    assert reg.report["label_parts"] == report["label_parts"]
    ref = gcmap.read_correspondence(str(tmp_path / "reg/correspondence.gcmcorr"))
    np.testing.assert_array_equal(reg.correspondence.corners, ref.corners)


def test_errors_are_typed_python_exceptions(tmp_path):
    with pytest.raises(gcmap.IoError) as e:
        gcmap.read_surface(str(tmp_path / "missing.white"))
    assert isinstance(e.value, OSError) and isinstance(e.value, gcmap.Error)
    assert "missing.white" in str(e.value) and "\n" not in str(e.value)
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], float)
    with pytest.raises(ValueError):  # InvalidInputError subclasses ValueError
        gcmap.prepare(v, np.array([[0, 1, 3]]), gcmap.Labels(np.zeros(3, np.int32)))
    with pytest.raises(gcmap.InvalidInputError):
        gcmap.prepare(v, np.array([[0, 1, 2]]), gcmap.Labels(np.zeros(2, np.int32)))
    (tmp_path / "bad.gcmcorr").write_bytes(b"GCMCORR\0" + b"\1" * 20)
    with pytest.raises(gcmap.IoError):
        gcmap.read_correspondence(str(tmp_path / "bad.gcmcorr"))


def test_long_calls_release_the_gil(fs5):
    d, v, f, labels = fs5
    p = gcmap.prepare(v, f, labels)
    with GilProbe() as probe:
        gcmap.map_surface(p, "intrinsic")
    assert probe.during > 5  # the other thread ran while the map was computed


@pytest.mark.skipif(not getattr(gcmap, "has_morph", False), reason="built without the morph stage")
def test_morph_faces_equals_the_cli(tmp_path):
    d = data_root() / "faces_menpo3d"
    s, t = gcmap.read_surface(str(d / "james.obj")), gcmap.read_surface(str(d / "template.ply"))
    ls, lt = gcmap.read_landmarks(str(d / "james.ljson")), gcmap.read_landmarks(str(d / "template.ljson"))
    assert ls.shape == (68, 3) and lt.shape == (68, 3)
    m = gcmap.morph_faces(s.vertices, s.faces, ls, t.vertices, t.faces, lt, frames=3)
    assert m.report["h"]["flipped_faces"] == 0 and m.report["graph"]["isomorphic"]
    assert len(m.frames) == 3 and all(f.shape == m.frames[0].shape for f in m.frames)
    cli("morph", d / "james.obj", d / "template.ply", "--landmarks-src", d / "james.ljson", "--landmarks-tgt",
        d / "template.ljson", "--frames", "3", "-q", "-o", tmp_path / "m")
    ref = gcmap.read_correspondence(str(tmp_path / "m/correspondence.gcmcorr"))
    np.testing.assert_array_equal(m.correspondence.corners, ref.corners)
    np.testing.assert_allclose(m.correspondence.weights, ref.weights, rtol=0, atol=1e-9)  # solves in parallel: last bits
    def rows_sorted(a):
        return a[np.lexsort(np.round(a, 3).T)]

    for i in (0, 2):  # the CLI's frame meshes hold the same points (read back in another vertex order)
        f = gcmap.read_surface(str(tmp_path / f"m/frames/frame_00{i}.ply"))
        assert f.faces.shape == m.faces.shape
        np.testing.assert_allclose(rows_sorted(f.vertices), rows_sorted(m.frames[i]), rtol=0, atol=1e-6)
    with pytest.raises(gcmap.InvalidInputError):
        gcmap.morph_faces(s.vertices, s.faces, ls[:60], t.vertices, t.faces, lt)
    # As-rigid-as-possible frames: the library's face_frame_positions behind both, so the middle frame is the CLI's.
    a = gcmap.morph_faces(s.vertices, s.faces, ls, t.vertices, t.faces, lt, frames=3, interpolation="arap")
    assert a.report["interpolation"]["method"] == "arap"
    cli("morph", d / "james.obj", d / "template.ply", "--landmarks-src", d / "james.ljson", "--landmarks-tgt",
        d / "template.ljson", "--frames", "3", "--interpolation", "arap", "-q", "-o", tmp_path / "a")
    f = gcmap.read_surface(str(tmp_path / "a/frames/frame_001.ply"))
    np.testing.assert_allclose(rows_sorted(f.vertices), rows_sorted(a.frames[1]), rtol=0, atol=1e-5)
    assert np.abs(a.frames[1] - m.frames[1]).max() > 1e-3  # not the linear blend
    with pytest.raises(gcmap.InvalidInputError, match="interpolation"):
        gcmap.morph_faces(s.vertices, s.faces, ls, t.vertices, t.faces, lt, interpolation="spline")


@pytest.mark.skipif(not getattr(gcmap, "has_morph", False), reason="built without the morph stage")
def test_morph_faces_report_equals_the_cli_report(tmp_path):
    # One pipeline (morph::register_face_pair) behind both: the same report for the same pair and options, method and
    # max_distance included (the Python copy used to ignore them), apart from what only the CLI knows (file names,
    # colours, frames, timings).
    d = data_root() / "faces_menpo3d"
    s, t = gcmap.read_surface(str(d / "james.obj")), gcmap.read_surface(str(d / "template.ply"))
    ls, lt = gcmap.read_landmarks(str(d / "james.ljson")), gcmap.read_landmarks(str(d / "template.ljson"))
    m = gcmap.morph_faces(s.vertices, s.faces, ls, t.vertices, t.faces, lt, frames=2, method="uniform",
                          max_distance=0.5)
    cli("morph", d / "james.obj", d / "template.ply", "--landmarks-src", d / "james.ljson", "--landmarks-tgt",
        d / "template.ljson", "--frames", "2", "--method", "uniform", "--max-distance", "0.5", "-q", "-o", tmp_path / "m")
    ref = json.loads((tmp_path / "m/report.json").read_text())

    def comparable(r):
        r = without_seconds(json.loads(json.dumps(r)))  # times of every stage and try
        # the frames (and how they are interpolated) are the CLI's outputs, not the registration's
        for k in ("frames", "interpolation"):
            r.pop(k, None)
        for side in ("source", "target"):
            r[side].pop("file", None)
            r[side].pop("color_source", None)
        for k in ("source_file", "target_file", "source_reordered_to_ibug68", "target_reordered_to_ibug68"):
            r["landmarks"].pop(k, None)
        return r

    assert m.report["registration_method"] == "uniform"
    a, b = comparable(m.report), comparable(ref)
    # the solves run in parallel: floating-point values agree to rounding, everything else exactly
    assert_reports_close(a, b)
    # max_distance reaches the library: a tolerance below james's largest projection distance (0.18) refuses
    with pytest.raises(gcmap.InvalidInputError, match="farther than the tolerance"):
        gcmap.morph_faces(s.vertices, s.faces, ls, t.vertices, t.faces, lt, frames=2, max_distance=0.01)
