"""gcmap.morph_images against `gcmap morph-image` on the same generated images (no data needed): the same report
numbers and the same frames, pixel for pixel; arrays and paths alike; typed errors with the CLI's message."""
import json

import numpy as np
import pytest

import gcmap
from conftest import GilProbe, cli, run_cli

Image = pytest.importorskip("PIL.Image")
pytestmark = pytest.mark.skipif(not gcmap.has_morph, reason="built without the morph stage")

# Reported per run, not results: left out of the comparisons.
VOLATILE = {"seconds", "frames"}


def png(path):
    return np.asarray(Image.open(path).convert("RGB"))


def scene(shift):
    """Label ids of a disc and a block on a background (the block reaches the image border), shifted in B."""
    y, x = np.mgrid[0:150, 0:200]
    lab = np.where((x - (65 + shift)) ** 2 + (y - 65) ** 2 <= 35 ** 2, 1, 0)
    lab[(x >= 130) & (y <= 70 + shift)] = 2
    return lab


@pytest.fixture(scope="module")
def pair(tmp_path_factory):
    t = tmp_path_factory.mktemp("morph")
    photo = np.array([[40, 90, 160], [230, 200, 40], [200, 40, 60]], np.uint8)
    flat = np.array([[0, 0, 255], [255, 255, 0], [255, 0, 0]], np.uint8)
    for name, shift in (("a", 0), ("b", 12)):
        s = scene(shift)
        Image.fromarray(photo[s]).save(t / f"{name}.png")
        Image.fromarray(flat[s]).save(t / f"l{name}.png")
    # Landmarks: the disc's centre and top, the block's inner corner and a point on its edge.
    (t / "la.csv").write_text("x,y\n65,65\n65,32\n130,70\n150,70\n")
    (t / "lb.csv").write_text("x,y\n77,65\n77,32\n130,82\n150,82\n")
    return t


def same_report(ours, theirs, skip=()):
    assert set(ours) == set(theirs) - {"frames"}
    for k in set(theirs) - VOLATILE - set(skip):
        assert ours[k] == theirs[k], k


def test_landmark_morph_equals_the_cli(pair, tmp_path):
    t = pair
    cli("morph-image", t / "a.png", t / "b.png", "--landmarks-a", t / "la.csv", "--landmarks-b", t / "lb.csv",
        "--frames", "5", "-q", "-o", tmp_path / "m")
    ref = json.loads((tmp_path / "m/report.json").read_text())
    m = gcmap.morph_images(str(t / "a.png"), str(t / "b.png"), landmarks_a=str(t / "la.csv"), landmarks_b=str(t / "lb.csv"))
    same_report(m.report, ref)
    assert m.report["h"]["flipped_faces"] == 0 and m.report["inbetween_folds_any_t"] == 0
    frames = m.frames(5)
    assert len(frames) == 5 and frames[0].shape == (150, 200, 3) and frames[0].dtype == np.uint8
    for i, f in enumerate(frames):
        np.testing.assert_array_equal(f, png(tmp_path / f"m/frame_{i:03d}.png"))
    np.testing.assert_array_equal(m.frame(0.5), frames[2])
    assert np.abs(m.frame(0.0).astype(int) - png(t / "a.png")).max() <= 1
    # Nodes go onto nodes: A's landmarks land on B's.
    la = np.loadtxt(t / "la.csv", delimiter=",", skiprows=1)
    lb = np.loadtxt(t / "lb.csv", delimiter=",", skiprows=1)
    np.testing.assert_allclose(m.carry_points(la), lb, rtol=0, atol=1e-6)
    np.testing.assert_array_equal(m.landmarks_a, la)
    assert m.warped.shape == m.vertices.shape == (ref["mesh"]["a_vertices"], 2)
    # The same from arrays (images and landmarks in memory).
    m2 = gcmap.morph_images(png(t / "a.png"), png(t / "b.png"), landmarks_a=la, landmarks_b=lb)
    same_report(m2.report, ref, skip=("a", "b"))
    assert "file" not in m2.report["a"] and m2.report["a"]["width"] == ref["a"]["width"]
    np.testing.assert_array_equal(m2.frame(0.25), png(tmp_path / "m/frame_001.png"))


def test_label_image_morph_equals_the_cli(pair, tmp_path):
    t = pair
    cli("morph-image", t / "a.png", t / "b.png", "--labels-a", t / "la.png", "--labels-b", t / "lb.png",
        "--frames", "3", "-q", "-o", tmp_path / "m")
    ref = json.loads((tmp_path / "m/report.json").read_text())
    ref_frames = [png(tmp_path / f"m/frame_{i:03d}.png") for i in range(3)]
    la, lb = png(t / "la.png"), png(t / "lb.png")

    def ids(rgb):  # one integer per colour, ordered as the colours (so the labels are numbered alike)
        return (rgb[..., 0].astype(np.int64) << 16) | (rgb[..., 1].astype(np.int64) << 8) | rgb[..., 2]

    for labels_a, labels_b in ((t / "la.png", t / "lb.png"), (la, lb), (ids(la), ids(lb))):
        m = gcmap.morph_images(t / "a.png", t / "b.png", labels_a=labels_a, labels_b=labels_b)
        same_report(m.report, ref, skip=("labels",))
        assert m.report["labels"]["junctions"] == ref["labels"]["junctions"]
        assert m.report["labels"]["cleanup_a"] == ref["labels"]["cleanup_a"]
        assert len(m.report["labels"]["labels"]) == len(ref["labels"]["labels"])
        for i, f in enumerate(m.frames(3)):
            np.testing.assert_array_equal(f, ref_frames[i])
    names = m.report["labels"]["labels"]  # integer labels are named by their id; the background cut in sectors
    assert "16711680" in names and "255|sector 0 of 16776960" in names, names


def test_bad_inputs_raise_the_cli_message(pair, tmp_path):
    t = pair
    (tmp_path / "short.csv").write_text("x,y\n10,10\n20,20\n")
    cases = [
        (gcmap.IoError, [tmp_path / "missing.png", t / "b.png", "--landmarks-a", t / "la.csv", "--landmarks-b", t / "lb.csv"],
         dict(a=tmp_path / "missing.png", b=t / "b.png", landmarks_a=t / "la.csv", landmarks_b=t / "lb.csv")),
        (gcmap.InvalidInputError, [t / "a.png", t / "b.png", "--landmarks-a", t / "la.csv", "--landmarks-b", tmp_path / "short.csv"],
         dict(a=t / "a.png", b=t / "b.png", landmarks_a=t / "la.csv", landmarks_b=tmp_path / "short.csv")),
        (gcmap.IoError, [t / "a.png", t / "b.png", "--landmarks-a", tmp_path / "nope.csv", "--landmarks-b", t / "lb.csv"],
         dict(a=t / "a.png", b=t / "b.png", landmarks_a=tmp_path / "nope.csv", landmarks_b=t / "lb.csv")),
    ]
    messages = []
    for kind, args, kwargs in cases:
        r = run_cli("morph-image", *args, "-o", tmp_path / "out")
        assert r.returncode == 1
        line = r.stderr.strip()
        assert line.count("\n") == 0 and line.startswith("gcmap: error: "), line
        with pytest.raises(kind) as e:
            gcmap.morph_images(kwargs.pop("a"), kwargs.pop("b"), **kwargs)
        assert str(e.value) == line[len("gcmap: error: "):]
        assert isinstance(e.value, gcmap.Error)
        messages.append(str(e.value))
    for m, name in zip(messages, ("missing.png", "short.csv", "nope.csv")):  # each names the file at fault
        assert name in m, m
    with pytest.raises(gcmap.InvalidInputError, match="give one of"):
        gcmap.morph_images(t / "a.png", t / "b.png")
    with pytest.raises(gcmap.InvalidInputError, match="uint8"):
        gcmap.morph_images(png(t / "a.png").astype(float), t / "b.png", labels_a=t / "la.png", labels_b=t / "lb.png")
    with pytest.raises(gcmap.InvalidInputError, match="labels_a is 100×150, its image"):
        gcmap.morph_images(t / "a.png", t / "b.png", labels_a=scene(0)[:, :100], labels_b=scene(12))
    m = gcmap.morph_images(t / "a.png", t / "b.png", landmarks_a=t / "la.csv", landmarks_b=t / "lb.csv")
    with pytest.raises(gcmap.InvalidInputError):
        m.frame(1.5)


def test_registration_and_frames_release_the_gil(pair):
    t = pair
    with GilProbe() as probe:
        m = gcmap.morph_images(t / "a.png", t / "b.png", landmarks_a=t / "la.csv", landmarks_b=t / "lb.csv", max_edge=1.5)
        m.frames(10)
    assert probe.during > 5  # the other thread ran while the images were registered and the frames rendered
