"""gcmap.register_cohort / read_cohort / group_maps: a small generated cohort registered from Python gives the CLI's
store (read with gcmap.read_cohort and, independently, with h5py); group maps against scipy; typed errors."""
import json
import shutil
import threading

import numpy as np
import pytest

import gcmap
from conftest import cli, run_cli

pytestmark = pytest.mark.skipif(not gcmap.has_cohort, reason="built without the cohort stage")


@pytest.fixture(scope="module")
def cohort(tmp_path_factory):
    """4 subjects of 1.5k vertices (0.3 s to register), registered by the CLI and from Python."""
    t = tmp_path_factory.mktemp("cohort")
    cli("synth", "-o", t / "study", "--cohort", "4", "--vertices", "1500", "--regions", "12")
    cli_report = json.loads(cli("cohort", "register", t / "study", "-o", t / "cli", "-j", "1", "--json").stdout)
    calls = []
    report = gcmap.register_cohort(t / "study", t / "py", progress=lambda *a: calls.append(a))
    return t, report, calls, cli_report


def test_report_and_progress(cohort):
    t, report, calls, cli_report = cohort
    # One run report (cohort_run_report_to_json) behind both front-ends: the same keys and values but the store's path
    # and the time.
    def comparable(r):
        return {k: v for k, v in r.items() if k not in ("store", "seconds")}

    assert comparable(report) == comparable(cli_report) and report.keys() == cli_report.keys()
    assert report["subjects"] == 4 and report["done"] == 4 and report["failed"] == 0 and report["skipped"] == 0
    assert report["failures"] == [] and report["method"] == "intrinsic" and report["seconds"]["total"] > 0
    assert report["store"] == str(t / "py/cohort.h5") and (t / "py/cohort.h5").is_file()
    assert calls == [(k, 4, None) for k in range(1, 5)]
    # Resumable: a second run finds every subject done (two at once, the callback from a worker thread).
    seen = []
    again = gcmap.register_cohort(t / "study", t / "py", jobs=2, threads=1,
                                  progress=lambda d, n, f: seen.append(threading.current_thread().name))
    assert again["skipped"] == 4 and again["done"] == 0 and len(seen) == 4


def test_python_store_equals_the_cli_store(cohort):
    t = cohort[0]
    a, b = gcmap.read_cohort(t / "py/cohort.h5"), gcmap.read_cohort(str(t / "cli/cohort.h5"))
    assert a["subjects"] == b["subjects"] == ["sub-001", "sub-002", "sub-003", "sub-004"]
    assert a["groups"] == b["groups"] and sorted(set(a["groups"])) == ["control", "patient"]
    assert a["attributes"] == b["attributes"] and "thickness" in a["attributes"]
    V = a["template"]["vertices"].shape[0]
    assert a["template"]["vertices"].shape == (V, 3) and a["template"]["faces"].shape[1] == 3
    for k in ("vertices", "faces", "labels"):
        np.testing.assert_array_equal(a["template"][k], b["template"][k])
    assert a["template"]["label_names"] == b["template"]["label_names"]
    np.testing.assert_array_equal(a["status"], np.ones(4))
    assert set(a["covariates"]) == set(b["covariates"]) and a["covariates"]
    for k in a["covariates"]:
        np.testing.assert_array_equal(a["covariates"][k], b["covariates"][k])
    assert set(a["diagnostics"]) == set(b["diagnostics"]) >= {"flipped_faces", "dice"}
    for k in set(a["diagnostics"]) - {"seconds"}:
        np.testing.assert_array_equal(a["diagnostics"][k], b["diagnostics"][k])
    np.testing.assert_array_equal(a["diagnostics"]["flipped_faces"], np.zeros(4))
    for k in a["attributes"]:
        x, y = a["data"][k], b["data"][k]
        assert x.shape == (4, V) and x.dtype == np.float32
        np.testing.assert_array_equal(x, y)  # NaN where unmapped, in the same places
    assert np.isfinite(a["data"]["thickness"]).mean() > 0.8


def test_read_cohort_equals_h5py(cohort):
    h5py = pytest.importorskip("h5py")
    t = cohort[0]
    ours = gcmap.read_cohort(t / "py/cohort.h5")
    with h5py.File(t / "py/cohort.h5", "r") as f:
        np.testing.assert_array_equal(f["template/vertices"][...], ours["template"]["vertices"])
        np.testing.assert_array_equal(f["template/faces"][...], ours["template"]["faces"])
        np.testing.assert_array_equal(f["template/labels"][...], ours["template"]["labels"])
        assert [s.decode() for s in f["subjects/id"][...]] == ours["subjects"]
        assert [s.decode() for s in f["attributes/names"][...]] == ours["attributes"]
        for k, v in ours["covariates"].items():
            np.testing.assert_array_equal(f["subjects/covariates/" + k][...], v)
        for k, v in ours["diagnostics"].items():
            np.testing.assert_array_equal(f["diagnostics/" + k][...], v)
        data = f["data"][...]
        assert data.shape == (4, ours["template"]["vertices"].shape[0], len(ours["attributes"]))
        for i, k in enumerate(ours["attributes"]):
            np.testing.assert_array_equal(data[:, :, i], ours["data"][k])


def test_failed_subject_is_reported_with_its_reason(cohort, tmp_path):
    t = cohort[0]
    shutil.copytree(t / "study", tmp_path / "study")
    (tmp_path / "study/sub-002/surf/lh.white").write_bytes(b"not a surface")
    r = gcmap.register_cohort(tmp_path / "study", tmp_path / "out")
    assert r["failed"] == 1 and r["done"] == 3
    [f] = r["failures"]
    assert f["subject"] == "sub-002" and "lh.white" in f["error"] and "\n" not in f["error"]
    status = gcmap.read_cohort(tmp_path / "out/cohort.h5")["status"]
    np.testing.assert_array_equal(status, [1, 0, 1, 1])


def test_callback_errors_are_raised_after_the_run(cohort, tmp_path):
    t = cohort[0]

    def boom(done, total, failure):
        raise KeyError("from the callback")

    with pytest.raises(KeyError, match="from the callback"):
        gcmap.register_cohort(t / "study", t / "py", progress=boom)


def test_bad_paths_raise_the_cli_message(tmp_path):
    r = run_cli("cohort", "register", tmp_path / "nothing", "-o", tmp_path / "out")
    assert r.returncode == 1
    with pytest.raises(gcmap.IoError) as e:
        gcmap.register_cohort(tmp_path / "nothing", tmp_path / "out")
    assert "nothing" in str(e.value) and r.stderr.strip() == "gcmap: error: " + str(e.value)
    with pytest.raises(gcmap.IoError, match="missing.h5"):
        gcmap.read_cohort(tmp_path / "missing.h5")
    (tmp_path / "bad.h5").write_bytes(b"\x89HDF\r\n\x1a\n" + b"\0" * 100)
    with pytest.raises(gcmap.IoError, match="bad.h5"):
        gcmap.read_cohort(tmp_path / "bad.h5")
    with pytest.raises(gcmap.InvalidInputError, match="intrinsic"):
        gcmap.register_cohort(tmp_path, tmp_path / "out", method="spherical")


def test_group_maps_against_scipy():
    stats = pytest.importorskip("scipy.stats")
    rng = np.random.default_rng(3)
    g = np.r_[np.zeros(14, int), np.ones(16, int)]
    Y = rng.normal(size=(30, 60))
    Y[g == 1, :10] += 1.0
    r = gcmap.group_maps(Y, g, permutations=0)
    t, p = stats.ttest_ind(Y[g == 1], Y[g == 0])  # equal variances: the GLM with the group alone
    np.testing.assert_allclose(r["t"], t, rtol=1e-10, atol=0)
    np.testing.assert_allclose(r["p"], p, rtol=1e-9, atol=1e-15)
    assert r["dof"] == 28
    pooled = np.sqrt((13 * Y[g == 0].var(0, ddof=1) + 15 * Y[g == 1].var(0, ddof=1)) / 28)
    np.testing.assert_allclose(r["d"], (Y[g == 1].mean(0) - Y[g == 0].mean(0)) / pooled, rtol=1e-10)
    # With covariates: the group coefficient's t of the least-squares fit.
    C = rng.normal(size=(30, 2))
    X = np.c_[np.ones(30), g, C]
    beta = np.linalg.lstsq(X, Y, rcond=None)[0]
    s2 = ((Y - X @ beta) ** 2).sum(0) / (30 - 4)
    rc = gcmap.group_maps(Y, g, C, permutations=0)
    np.testing.assert_allclose(rc["t"], beta[1] / np.sqrt(s2 * np.linalg.inv(X.T @ X)[1, 1]), rtol=1e-9)
    assert rc["dof"] == 26
    # Permutations and TFCE over a mesh (a strip of triangles over the 60 vertices): the planted columns come out.
    F = np.array([[i, i + 1, i + 2] for i in range(58)])
    Y2 = Y.copy()
    Y2[g == 1, :10] += 1.0  # 2 SD in all
    rp = gcmap.group_maps(Y2, g, faces=F, permutations=200, seed=5)
    assert rp["permutations"] == 200 and rp["tfce"].shape == rp["p_tfce"].shape == (60,)
    assert (rp["p_max_t"][:10] < 0.05).sum() >= 8 and (rp["p_max_t"][10:] < 0.05).sum() <= 2
    order = np.argsort(-np.abs(rp["t"]))  # family-wise p grows as |t| falls
    assert np.all(np.diff(rp["p_max_t"][order]) >= 0)
    with pytest.raises(gcmap.InvalidInputError):
        gcmap.group_maps(Y, g[:5])
    with pytest.raises(gcmap.InvalidInputError, match="faces"):
        gcmap.group_maps(Y, g, faces=F + 10)
