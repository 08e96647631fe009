#!/usr/bin/env python3
"""Includes go one way (README, "Library layout"): reads every #include "gcmap/..." / <gcmap/...> in src/ and
include/ and fails when a file of one stage includes a header of a stage later than its own in STAGES, when a file
includes the removed io/bytes.hpp, or when an allow-list entry no longer occurs; and that files hold one idea each
(README, "Library layout"): no library or binding source over 600 lines, no command file over 250 (a command parses
options, calls the library and writes what it returns).
Also checks itself: a planted backwards include must be caught (--self-test)."""
import argparse
import os
import re
import sys
import tempfile

# The documented order: a stage may include its own headers and those of earlier stages only.
STAGES = ["util", "mesh", "io", "graph", "prepare", "synth", "eval", "map", "register", "render", "cohort", "learn",
          "morph"]

# Arrows that still point backwards, each with the reason it is left (file, included header).
ALLOWED = {}

# The grab-bag io/bytes.hpp is gone (split into io/read_file, write_file, temporaries, file_names, cursor and
# util/number_format, text_encoding); no file may bring it back.
BYTES_HPP_USERS = set()

INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]gcmap/([^>"]+)[>"]')


def stage_of_header(rel):
    """Stage of a header path below include/gcmap/ (e.g. 'cohort/learn/plots.hpp' -> 'learn'); None for
    gcmap/errors.hpp and other top-level headers, which every stage may include."""
    parts = rel.split("/")
    if len(parts) < 2:
        return None
    if parts[0] == "cohort" and parts[1] in ("learn", "stats"):
        return "learn"
    return parts[0]


def stage_of_file(root, path):
    rel = os.path.relpath(path, root).replace(os.sep, "/")
    parts = rel.split("/")
    if parts[0] == "include" and len(parts) > 2 and parts[1] == "gcmap":
        return stage_of_header("/".join(parts[2:])), rel
    if parts[0] == "src" and len(parts) > 2:
        return stage_of_header("/".join(parts[1:])), rel
    return None, rel


def check(root):
    problems, seen_allowed, count = [], set(), 0
    for top in ("src", "include"):
        for folder, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if not name.endswith((".hpp", ".cpp", ".h")):
                    continue
                path = os.path.join(folder, name)
                stage, rel = stage_of_file(root, path)
                if stage is None:
                    continue
                if stage not in STAGES:
                    problems.append(f"{rel}: stage '{stage}' is not in the documented order {STAGES}")
                    continue
                with open(path, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        count += 1
                        header = m.group(1)
                        if header == "io/bytes.hpp" and rel not in BYTES_HPP_USERS and rel != "include/gcmap/io/bytes.hpp":
                            problems.append(f"{rel}:{number}: includes the removed gcmap/io/bytes.hpp; include "
                                            "what it uses (io/read_file.hpp, io/write_file.hpp, ...)")
                        to = stage_of_header(header)
                        if to is None or to == stage:
                            continue
                        if to not in STAGES:
                            problems.append(f"{rel}:{number}: includes gcmap/{header} of unknown stage '{to}'")
                        elif STAGES.index(to) > STAGES.index(stage):
                            if (rel, header) in ALLOWED:
                                seen_allowed.add((rel, header))
                            else:
                                problems.append(f"{rel}:{number}: {stage} includes gcmap/{header} of the later "
                                                f"stage {to} (order: {' < '.join(STAGES)})")
    for entry in sorted(set(ALLOWED) - seen_allowed):
        problems.append(f"allow-list entry no longer needed: {entry[0]} includes gcmap/{entry[1]}")
    return problems, count


# Longest file of each kind, in lines.
MAX_SOURCE_LINES = 600
MAX_COMMAND_LINES = 250


def check_sizes(root):
    """Files over their size bound: every .cpp/.hpp below src/, include/ and python/src/ (600 lines), and the
    command files apps/gcmap/cmd_*.cpp (250 lines)."""
    problems = []
    tops = [("src", MAX_SOURCE_LINES), ("include", MAX_SOURCE_LINES), (os.path.join("python", "src"), MAX_SOURCE_LINES),
            (os.path.join("apps", "gcmap"), MAX_SOURCE_LINES)]
    for top, limit in tops:
        for folder, _, files in os.walk(os.path.join(root, top)):
            for name in sorted(files):
                if not name.endswith((".hpp", ".cpp", ".h")):
                    continue
                path = os.path.join(folder, name)
                bound = MAX_COMMAND_LINES if top.endswith("gcmap") and name.startswith("cmd_") else limit
                with open(path, encoding="utf-8", errors="replace") as f:
                    lines = sum(1 for _ in f)
                if lines > bound:
                    rel = os.path.relpath(path, root).replace(os.sep, "/")
                    problems.append(f"{rel}: {lines} lines (at most {bound}: split it where its ideas part)")
    return problems


def self_test():
    """A planted backwards include (mesh -> register) and a stale allow-list entry must both be reported."""
    with tempfile.TemporaryDirectory() as d:
        os.makedirs(os.path.join(d, "src", "mesh"))
        os.makedirs(os.path.join(d, "include", "gcmap", "register"))
        with open(os.path.join(d, "src", "mesh", "x.cpp"), "w") as f:
            f.write('#include "gcmap/register/y.hpp"\n#include <gcmap/io/z.hpp>\n')
        with open(os.path.join(d, "include", "gcmap", "register", "y.hpp"), "w") as f:
            f.write('#include "gcmap/mesh/mesh.hpp"\n#include "gcmap/errors.hpp"\n')
        problems, count = check(d)
        assert count == 4, count
        assert len(problems) == 2 and "mesh includes gcmap/register/y.hpp" in problems[0] \
            and "gcmap/io/z.hpp" in problems[1], problems
        ALLOWED[("src/mesh/x.cpp", "register/y.hpp")] = "planted"
        ALLOWED[("src/mesh/gone.cpp", "register/y.hpp")] = "stale"
        try:
            problems, _ = check(d)
        finally:
            del ALLOWED[("src/mesh/x.cpp", "register/y.hpp")]
            del ALLOWED[("src/mesh/gone.cpp", "register/y.hpp")]
        assert len(problems) == 2 and "no longer needed" in problems[1], problems
        # A command file over its bound and a library file over its own are both named; one at the bound is not.
        os.makedirs(os.path.join(d, "apps", "gcmap"))
        for rel, n in (("apps/gcmap/cmd_big.cpp", MAX_COMMAND_LINES + 1), ("apps/gcmap/cmd_ok.cpp", MAX_COMMAND_LINES),
                       ("src/mesh/long.cpp", MAX_SOURCE_LINES + 1)):
            with open(os.path.join(d, rel), "w") as f:
                f.write("//\n" * n)
        sizes = check_sizes(d)
        assert len(sizes) == 2 and "long.cpp" in sizes[0] and "cmd_big.cpp" in sizes[1], sizes


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("root", help="the repository (with src/ and include/)")
    args = ap.parse_args()
    self_test()
    problems, count = check(args.root)
    sizes = check_sizes(args.root)
    for p in problems + sizes:
        print(p)
    print(f"{count} gcmap includes read; {len(problems)} against the order {' < '.join(STAGES)}; "
          f"{len(sizes)} files over their size bound")
    return 1 if problems or sizes else 0


if __name__ == "__main__":
    sys.exit(main())
