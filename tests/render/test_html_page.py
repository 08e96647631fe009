#!/usr/bin/env python3
"""`gcmap map --html` opened from disk in headless Chromium: no console error, the 3D canvas is not blank, the page
names the map's regions; and without the Niivue bundle the page says why the 3D view is missing.

Exit 77 (skip) when chromium is not installed (make deps installs it). The screenshot stays in --keep.
"""
import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from PIL import Image

ap = argparse.ArgumentParser()
ap.add_argument("--gcmap", required=True)
ap.add_argument("--keep", required=True, help="folder for the screenshot")
a = ap.parse_args()
chromium = shutil.which("chromium")
if not chromium:
    print("chromium not installed: skipped")
    sys.exit(77)

FLAGS = ["--headless", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-quic", "--window-size=1000,1400", "--virtual-time-budget=20000", "--enable-logging=stderr",
         "--v=0"]


def browse(page, *extra, profile):
    return subprocess.run([chromium, *FLAGS, f"--user-data-dir={profile}", *extra, f"file://{page}"],
                          capture_output=True, text=True, timeout=240)


def run(*args, env=None):
    r = subprocess.run([a.gcmap, *map(str, args)], capture_output=True, text=True, env=env)
    if r.returncode != 0:
        sys.exit(f"gcmap {' '.join(map(str, args))} failed: {r.stderr}")
    return r


failures = []
with tempfile.TemporaryDirectory() as tmp:
    t = Path(tmp)
    run("synth", "-o", t / "s", "--vertices", "6000")
    surf, labels = t / "s/base/surf/lh.white", t / "s/base/label/lh.aparc.annot"
    run("map", surf, "--labels", labels, "-o", t / "m.obj", "--html")
    page = t / "m.html"
    print(f"page: {page.stat().st_size / 1e6:.2f} MB")
    names = {e["name"] for e in json.loads(run("dump", labels).stdout)["table"]}
    dom = browse(page, "--dump-dom", profile=t / "p1")
    html = dom.stdout
    m = re.search(r'<div id="status">([^<]*)</div>', html)
    status = m.group(1) if m else "missing"
    print("status:", status)
    if not status.startswith("loaded 1 surfaces"):
        failures.append(f"status after loading: {status}")
    console = [l for l in dom.stderr.splitlines() if "CONSOLE" in l]
    errors = [l for l in console if re.search(r"error|uncaught|exception", l, re.I)]
    if errors:
        failures.append("console errors: " + " | ".join(errors[:5]))
    titled = set(re.findall(r'<polygon class="region" data-name="([^"]+)"', html))
    print(f"regions named on the map: {len(titled)}")
    if len(titled) < 20 or not titled <= names:
        failures.append(f"map regions named on the page: {len(titled)}; unknown: {sorted(titled - names)[:5]}")
    shot = Path(a.keep) / "html_page_screenshot.png"
    shot.parent.mkdir(parents=True, exist_ok=True)
    browse(page, f"--screenshot={shot}", profile=t / "p2")
    rect = re.search(r"canvas (\d+),(\d+),(\d+),(\d+)", status)
    if not shot.exists() or not rect:
        failures.append("no screenshot or no canvas position")
    else:
        x, y, w, h = map(int, rect.groups())
        img = Image.open(shot).convert("RGB").crop((x + 2, y + 2, x + w - 2, y + h - 2))
        px = list(img.getdata())
        drawn = sum(1 for p in px if min(p) < 235) / len(px)
        colours = len(set((r // 16, g // 16, b // 16) for r, g, b in px))
        print(f"canvas {w}x{h}: {drawn:.1%} drawn, {colours} colour bins; screenshot {shot}")
        if drawn < 0.05 or colours < 12:
            failures.append(f"the 3D canvas looks blank ({drawn:.1%} drawn, {colours} colour bins)")
    # Without the viewer bundle: still a page with the maps and tables, saying why there is no 3D view.
    env = dict(os.environ, GCMAP_NIIVUE=str(t / "missing.js"))
    run("map", surf, "--labels", labels, "-o", t / "n.obj", "--html", env=env)
    text = (t / "n.html").read_text()
    if "No 3D view" not in text or "<canvas" in text or 'class="region"' not in text:
        failures.append("the page without Niivue does not say why the 3D view is missing")

for f in failures:
    print("FAIL:", f)
print(f"{0 if failures else 1} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
