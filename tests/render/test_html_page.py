#!/usr/bin/env python3
"""`gcmap map --html` opened from disk in headless Chromium: no console error, the 3D canvas is not blank, the page
names the map's regions; and without the Niivue bundle the page says why the 3D view is missing.

Exit 77 (skip) when chromium is not installed (make deps installs it). The screenshot stays in --keep.
"""
import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from browser_checks import blank_canvas, browse, chromium_or_skip, console_errors

ap = argparse.ArgumentParser()
ap.add_argument("--gcmap", required=True)
ap.add_argument("--keep", required=True, help="folder for the screenshot")
a = ap.parse_args()
chromium = chromium_or_skip()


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
    dom = browse(chromium, f"file://{page}", "--dump-dom", profile=t / "p1")
    html = dom.stdout
    m = re.search(r'<div id="status">([^<]*)</div>', html)
    status = m.group(1) if m else "missing"
    print("status:", status)
    if not status.startswith("loaded 1 surfaces"):
        failures.append(f"status after loading: {status}")
    errors = console_errors(dom.stderr)
    if errors:
        failures.append("console errors: " + " | ".join(errors[:5]))
    titled = set(re.findall(r'<polygon class="region" data-name="([^"]+)"', html))
    print(f"regions named on the map: {len(titled)}")
    if len(titled) < 20 or not titled <= names:
        failures.append(f"map regions named on the page: {len(titled)}; unknown: {sorted(titled - names)[:5]}")
    shot = Path(a.keep) / "html_page_screenshot.png"
    shot.parent.mkdir(parents=True, exist_ok=True)
    browse(chromium, f"file://{page}", f"--screenshot={shot}", profile=t / "p2")
    failure = blank_canvas(shot, status)
    if failure:
        failures.append(failure)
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
