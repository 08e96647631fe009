#!/usr/bin/env python3
"""The written style is enforced (.clang-format): every tracked .cpp/.hpp of the project must be left unchanged by
clang-format. Fails listing the files that are not, with the command that fixes them (`make format`).
Also checks itself: a planted badly formatted file must be caught (--self-test)."""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile


def unformatted(clang_format, root, files):
    """Files of `files` (paths relative to root) that clang-format would change."""
    bad = []
    for start in range(0, len(files), 50):
        chunk = files[start:start + 50]
        r = subprocess.run([clang_format, "--dry-run", "--Werror", "--style=file"] + chunk, cwd=root,
                           capture_output=True, text=True)
        if r.returncode != 0:
            for line in r.stderr.splitlines():
                if ": error:" in line:
                    path = line.split(":", 1)[0]
                    if path not in bad:
                        bad.append(path)
            if not bad:  # an error that names no file (clang-format itself failed)
                raise SystemExit("clang-format failed: " + r.stderr.strip()[:500])
    return bad


def tracked_sources(root):
    out = subprocess.run(["git", "ls-files", "*.cpp", "*.hpp"], cwd=root, capture_output=True, text=True, check=True)
    return [f for f in out.stdout.split() if f]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("root")
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    clang_format = shutil.which("clang-format")
    if not clang_format:
        print("clang-format not found (scripts/install-deps.sh installs Debian's clang-format)", file=sys.stderr)
        return 1
    if a.self_test:
        with tempfile.TemporaryDirectory() as d:
            shutil.copy(os.path.join(a.root, ".clang-format"), d)
            with open(os.path.join(d, "bad.cpp"), "w") as f:
                f.write("int  f( int x ){return x;}\n")
            with open(os.path.join(d, "good.cpp"), "w") as f:
                f.write("int f(int x) {\n  return x;\n}\n")
            got = unformatted(clang_format, d, ["bad.cpp", "good.cpp"])
            if got != ["bad.cpp"]:
                print("self-test: expected ['bad.cpp'], got", got, file=sys.stderr)
                return 1
    files = tracked_sources(a.root)
    if not files:
        print("no tracked sources found under", a.root, file=sys.stderr)
        return 1
    bad = unformatted(clang_format, a.root, files)
    if bad:
        print(f"{len(bad)} of {len(files)} files are not formatted as .clang-format says (run `make format`):",
              file=sys.stderr)
        for b in bad:
            print("  " + b, file=sys.stderr)
        return 1
    print(f"{len(files)} files formatted as .clang-format says")
    return 0


if __name__ == "__main__":
    sys.exit(main())
