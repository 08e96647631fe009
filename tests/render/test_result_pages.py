#!/usr/bin/env python3
"""The pages of `gcmap register --html`, `gcmap morph-image --html` and `gcmap cohort register --html`, opened from disk
in headless Chromium: no console error; the 3D canvas is not blank and loads both surfaces (register); the maps
name the right regions; the morph slider shows the frame it is moved to (a screenshot of the page opened at
#frame=K matches frame K's PNG better than the other end's); the cohort page (written without the Niivue bundle, as where npm is missing) says why it has no 3D view and lists
every subject. One browser run per page (the DOM and the screenshot together).

Exit 77 (skip) when chromium is not installed (make deps installs it). Screenshots stay in --keep.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image, ImageDraw

from browser_checks import blank_canvas, browse, chromium_or_skip, console_errors

ap = argparse.ArgumentParser()
ap.add_argument("--gcmap", required=True)
ap.add_argument("--keep", required=True, help="folder for the screenshots")
ap.add_argument("--only", default="register,morph,cohort")
a = ap.parse_args()
chromium = chromium_or_skip()
keep = Path(a.keep)
keep.mkdir(parents=True, exist_ok=True)

failures = []


def run(*args):
    r = subprocess.run([a.gcmap, *map(str, args)], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"gcmap {' '.join(map(str, args))} failed: {r.stderr}")
    return r


def load(page, what, tmp, fragment="", shot=None):
    """The page after its scripts ran (and a screenshot in the same run); console errors are failures."""
    extra = [f"--screenshot={shot}"] if shot else []
    d = browse(chromium, f"file://{page}{fragment}", "--dump-dom", *extra, profile=tmp / f"p-{what}{fragment[1:]}")
    errors = console_errors(d.stderr)
    if errors:
        failures.append(f"{what}: console errors: " + " | ".join(errors[:5]))
    return d.stdout


def status_of(html):
    m = re.search(r'<div id="status">([^<]*)</div>', html)
    return m.group(1) if m else "missing"


def canvas_check(shot, status, what):
    failure = blank_canvas(shot, status, what)
    if failure:
        failures.append(failure)


def check_register(t):
    run("synth", "-o", t / "s", "--vertices", "4000", "--subjects", "1")
    src, tgt = t / "s/base", t / "s/sub-001"
    run("register", src / "surf/lh.white", tgt / "surf/lh.white", "--labels-src", src / "label/lh.aparc.annot",
        "--labels-tgt", tgt / "label/lh.aparc.annot", "-o", t / "reg", "--html")
    page = t / "reg/report.html"
    print(f"register page: {page.stat().st_size / 1e6:.2f} MB")
    shot = keep / "register_page_screenshot.png"
    html = load(page, "register", t, shot=shot)
    status = status_of(html)
    print("register status:", status)
    if not status.startswith("loaded 2 surfaces"):
        failures.append(f"register: status after loading: {status}")
    names = {e["name"] for e in json.loads(run("dump", src / "label/lh.aparc.annot").stdout)["table"]}
    maps = re.findall(r'<svg[^>]*class="map">(.*?)</svg>', html, re.S)
    if len(maps) < 2:
        failures.append(f"register: {len(maps)} planar maps on the page (expected h and the target's)")
    for i, m in enumerate(maps):
        titled = set(re.findall(r'<polygon class="region" data-name="([^"]+)"', m))
        print(f"register map {i}: {len(titled)} regions named")
        if len(titled) < 20 or not titled <= names:
            failures.append(f"register map {i}: {len(titled)} regions named; unknown: {sorted(titled - names)[:5]}")
    for b in ("target labels carried back", "log area ratio", "flipped in h", "target: atlas"):
        if b not in html:
            failures.append(f"register: no '{b}' layer button")
    if "<h3>methods</h3>" not in html or "intrinsic" not in html:
        failures.append("register: no comparison table")
    canvas_check(shot, status, "register")


def check_morph(t):
    # Two drawn pictures (no data needed): a disc and a square moved between them, landmarks at their corners.
    def picture(path, shift):
        im = Image.new("RGB", (200, 150), (40, 90, 160))
        d = ImageDraw.Draw(im)
        d.ellipse((30 + shift, 30, 90 + shift, 90), fill=(230, 200, 40))
        d.rectangle((120, 40 + shift // 2, 170, 110 + shift // 2), fill=(200, 40, 60))
        im.save(path)
    picture(t / "a.png", 0)
    picture(t / "b.png", 24)
    (t / "la.csv").write_text("x,y\n60,60\n145,75\n60,30\n145,40\n")
    (t / "lb.csv").write_text("x,y\n84,60\n145,87\n84,30\n145,52\n")
    run("morph-image", t / "a.png", t / "b.png", "--landmarks-a", t / "la.csv", "--landmarks-b", t / "lb.csv",
        "-o", t / "mo", "--frames", "5", "--html", "-q")
    page = t / "mo/report.html"
    print(f"morph page: {page.stat().st_size / 1e6:.2f} MB")
    html = load(page, "morph", t, "#frame=4", shot=keep / "morph_page_frame4.png")
    info = re.search(r'<span id="frameinfo0"[^>]*>([^<]*)</span>', html)
    print("morph slider:", info.group(1) if info else "missing")
    if not info or not info.group(1).startswith("frame 4 of 5, t = 1.000"):
        failures.append(f"morph: the slider did not move to frame 4 ({info.group(1) if info else 'no info'})")
    if not re.search(r'<img id="frame0"[^>]*data-index="4"', html):
        failures.append("morph: the picture does not show frame 4")
    maps = re.findall(r'<svg[^>]*class="map">(.*?)</svg>', html, re.S)
    regions = [set(re.findall(r'data-name="(region \d+)"', m)) for m in maps]
    n_regions = json.loads((t / "mo/report.json").read_text())["graph"]["regions"]
    if len(maps) != 2 or any(len(r) != n_regions for r in regions):
        failures.append(f"morph: maps name {[len(r) for r in regions]} regions, the graph has {n_regions}")
    # The slider really changes the picture: screenshots at frame 0 and 4 against the frames written, where the page
    # says the picture is.
    f0 = Image.open(t / "mo/frame_000.png").convert("RGB")
    f4 = Image.open(t / "mo/frame_004.png").convert("RGB")

    def diff(x, y):
        return sum(abs(p - q) for pp, qq in zip(x.getdata(), y.getdata()) for p, q in zip(pp, qq)) / (x.width * x.height * 3)

    # One browser run: the page opened at #frame=4 (the picture starts at frame 0 without the slider's handler).
    for k, own, other in ((4, f4, f0),):
        shot = keep / f"morph_page_frame{k}.png"
        dom = html
        rect = re.search(r'data-rect="(\d+),(\d+),(\d+),(\d+)"', dom)
        if not rect or not shot.exists():
            failures.append(f"morph #frame={k}: no screenshot or no picture position")
            continue
        x, y, w, h = map(int, rect.groups())
        c = Image.open(shot).convert("RGB").crop((x, y, x + w, y + h)).resize(own.size)
        d_own, d_other = diff(c, own), diff(c, other)
        print(f"morph #frame={k}: picture at ({x}, {y}, {w}x{h}); mean difference to its frame {d_own:.1f}, "
              f"to the other end {d_other:.1f}")
        if not (d_own * 3 < d_other and d_own < 8):
            failures.append(f"morph #frame={k}: the page does not show frame {k} ({d_own:.1f} vs {d_other:.1f})")


def check_cohort(t):
    # Written without the Niivue bundle (as where npm is missing): the 3D path is the register page's, and this
    # saves a software-WebGL run; the page must say why there is no 3D view and still list every subject.
    run("synth", "-o", t / "study", "--vertices", "3000", "--cohort", "3")
    env = dict(os.environ, GCMAP_NIIVUE=str(t / "missing.js"))
    r = subprocess.run([a.gcmap, "cohort", "register", str(t / "study"), "-o", str(t / "co"), "-j", "2", "--html"],
                       capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"gcmap cohort register failed: {r.stderr}")
    page = t / "co/cohort.html"
    print(f"cohort page (no Niivue): {page.stat().st_size / 1e6:.2f} MB")
    html = load(page, "cohort", t, shot=keep / "cohort_page_screenshot.png")
    if "No 3D view" not in html or "<canvas" in html:
        failures.append("cohort: the page without Niivue does not say why the 3D view is missing")
    ids = [l.split("\t")[0] for l in (t / "study/participants.tsv").read_text().splitlines()[1:] if l.strip()]
    rows = [i for i in ids if re.search(rf"<tr><td>{i}</td>.*?<td>registered</td>.*?</tr>", html)]
    print(f"cohort table: {rows}")
    if sorted(rows) != sorted(ids):
        failures.append(f"cohort: the table lists {rows}, the study {ids}")


with tempfile.TemporaryDirectory() as tmp:
    for name in a.only.split(","):
        sub = Path(tmp) / name
        sub.mkdir()
        {"register": check_register, "morph": check_morph, "cohort": check_cohort}[name](sub)

for f in failures:
    print("FAIL:", f)
print(f"{0 if failures else 1} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
