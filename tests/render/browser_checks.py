"""What the headless-Chromium page tests share: the browser flags, one page load, console errors, and the check that
a 3D canvas in a screenshot is not blank."""
import re
import shutil
import subprocess
import sys

from PIL import Image

FLAGS = ["--headless", "--no-sandbox", "--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
         "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--disable-quic", "--window-size=1000,1400", "--virtual-time-budget=20000", "--enable-logging=stderr",
         "--v=0"]


def chromium_or_skip():
    """Debian's chromium, or exit 77 (ctest's SKIP_RETURN_CODE) when it is not installed."""
    chromium = shutil.which("chromium")
    if not chromium:
        print("chromium not installed: skipped")
        sys.exit(77)
    return chromium


def browse(chromium, url, *extra, profile):
    return subprocess.run([chromium, *FLAGS, f"--user-data-dir={profile}", *extra, url],
                          capture_output=True, text=True, timeout=240)


def console_errors(stderr):
    return [l for l in stderr.splitlines() if "CONSOLE" in l and re.search(r"error|uncaught|exception", l, re.I)]


def blank_canvas(shot, status, what=""):
    """The failure message when the screenshot is missing, the status names no canvas rectangle ("canvas x,y,w,h"),
    or the canvas inside it is blank (under 5% drawn or under 12 colour bins); None when it is drawn."""
    prefix = f"{what}: " if what else ""
    rect = re.search(r"canvas (\d+),(\d+),(\d+),(\d+)", status)
    if not shot.exists() or not rect:
        return f"{prefix}no screenshot or no canvas position"
    x, y, w, h = map(int, rect.groups())
    img = Image.open(shot).convert("RGB").crop((x + 2, y + 2, x + w - 2, y + h - 2))
    px = list(img.getdata())
    drawn = sum(1 for p in px if min(p) < 235) / len(px)
    colours = len(set((r // 16, g // 16, b // 16) for r, g, b in px))
    print(f"{prefix}canvas {w}x{h}: {drawn:.1%} drawn, {colours} colour bins; screenshot {shot}")
    if drawn < 0.05 or colours < 12:
        return f"{prefix}the 3D canvas looks blank ({drawn:.1%} drawn, {colours} colour bins)"
    return None
