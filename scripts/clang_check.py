#!/usr/bin/python3
"""CI's second compiler: every translation unit of the project through Clang.

Usage: clang_check.py BUILD_DIR [JOBS]

BUILD_DIR is a configured Clang build (preset clang-check, which exports
compile_commands.json). Each unit's own compile command is run with
-fsyntax-only instead of producing an object: Clang parses it, instantiates
every template it uses and reports every front-end diagnostic, with the
project's warnings as errors (cmake/LiedynWarnings.cmake) — what a second
compiler is in CI for — without the optimiser and code generator, which are
most of a Clang build's time. The tests run once, with GCC (preset ci).
Prints each failing unit's diagnostics and exits 1 if any unit failed.

Most of a unit's -fsyntax-only time is parsing the same system headers
(Eigen, Ceres, GoogleTest, the standard library: ~3 s of a light unit's 5 s
on the project's machine). So the units are grouped by their exact compile
flags, and each group of two or more parses those headers once, into a
Clang precompiled header (PREFIX below) that its units load with
-include-pch. Only system headers are in it: the project's own code is
parsed, and diagnosed, in every unit as before; GoogleTest only in the
test units' prefix. A unit that forgot to include one of those headers
(standard, Eigen, Ceres) is not caught here, but by the GCC build, which
compiles every unit without a prefix. A group whose header fails to build
is checked without one (and said so), and so is a unit that cannot load it.
"""
import json
import os
import shlex
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor


PREFIX = """// scripts/clang_check.py's precompiled prefix: system headers only
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>
#include <Eigen/Dense>
#include <ceres/ceres.h>
"""
# GoogleTest's macros (FAIL, SUCCEED, TEST, ...) only where the units use it
PREFIX_TESTS = """#include <gmock/gmock.h>
#include <gtest/gtest.h>
"""


def unit_flags(entry):
    """The unit's compile command without the object, dependency file,
    -c and the source: what its group shares."""
    args = shlex.split(entry["command"])
    while args and os.path.basename(args[0]) == "ccache":  # a compiler launcher
        args = args[1:]
    out = []
    skip = False
    for a in args:
        if skip:
            skip = False
            continue
        if a == "-o":  # the object file: none is written
            skip = True
            continue
        if a.startswith("-M"):  # -MD -MT X -MF Y: no dependency file either
            if a in ("-MT", "-MF", "-MQ"):
                skip = True
            continue
        if a == "-c" or a == entry["file"]:
            continue
        out.append(a)
    return out


def build_prefix(key, path):
    """The prefix header compiled with a group's flags into path; None if it
    cannot be (the group is then checked without it). The test units' groups
    (built in a tests/ directory) get GoogleTest in it too."""
    directory, flags = key
    header = os.path.splitext(path)[0] + ".hpp"
    with open(header, "w") as f:
        f.write(PREFIX + (PREFIX_TESTS if os.path.basename(directory) == "tests" else ""))
    p = subprocess.run(list(flags) + ["-x", "c++-header", header, "-o", path], cwd=directory,
                       capture_output=True, text=True)
    return (path if p.returncode == 0 else None), p.stdout + p.stderr


def syntax_only(entry, pch):
    flags = unit_flags(entry)
    t0 = time.perf_counter()
    for prefix in ([["-include-pch", pch]] if pch else []) + [[]]:
        out = flags[:1] + ["-fsyntax-only"] + prefix + flags[1:] + ["-c", entry["file"]]
        p = subprocess.run(out, cwd=entry["directory"], capture_output=True, text=True)
        text = p.stdout + p.stderr
        # a unit that cannot load its group's prefix is checked again without it
        if not (prefix and p.returncode != 0 and ("precompiled" in text or "PCH" in text)):
            break
    return entry["file"], p.returncode, text, time.perf_counter() - t0


def main():
    build = sys.argv[1]
    jobs = int(sys.argv[2]) if len(sys.argv) > 2 else os.cpu_count() or 1
    with open(os.path.join(build, "compile_commands.json")) as f:
        entries = json.load(f)
    if not entries:
        sys.exit(f"clang_check: no compile commands in {build}/compile_commands.json")
    failed = 0
    times = []
    t0 = time.perf_counter()
    groups = {}
    for entry in entries:
        groups.setdefault((entry["directory"], tuple(unit_flags(entry))), []).append(entry)
    pch_dir = os.path.join(os.path.abspath(build), "clang_check_pch")
    os.makedirs(pch_dir, exist_ok=True)
    shared = [key for key, members in groups.items() if len(members) > 1]
    pch = {}
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        built = pool.map(lambda kv: build_prefix(kv[1], os.path.join(pch_dir, f"prefix{kv[0]}.pch")),
                         enumerate(shared))
        for key, (path, text) in zip(shared, built):
            pch[key] = path
            if path is None:
                print(f"--- prefix header for {len(groups[key])} units in {key[0]} failed; "
                      f"they are checked without it:\n{text}", flush=True)
    # the longest units first, so that no job is left with one at the end
    order = sorted(entries, key=lambda e: -os.path.getsize(e["file"]))
    jobs_in = [(e, pch.get((e["directory"], tuple(unit_flags(e))))) for e in order]
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for path, rc, text, seconds in pool.map(lambda a: syntax_only(*a), jobs_in):
            times.append((seconds, os.path.relpath(path)))
            if rc != 0 or text.strip():
                print(f"--- {os.path.relpath(path)} (exit {rc})\n{text}", flush=True)
                failed += rc != 0
    times.sort(reverse=True)
    print(f"clang_check: {len(entries)} translation units, {failed} failed, {time.perf_counter() - t0:.0f} s "
          f"on {jobs} jobs, {sum(p is not None for p in pch.values())} prefix headers ({sum(t for t, _ in times):.0f} s of unit time); the slowest: "
          + ", ".join(f"{p} {t:.0f} s" for t, p in times[:8]))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
