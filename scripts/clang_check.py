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
"""
import json
import os
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor


def syntax_only(entry):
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
        out.append(a)
    out.insert(1, "-fsyntax-only")
    p = subprocess.run(out, cwd=entry["directory"], capture_output=True, text=True)
    return entry["file"], p.returncode, p.stdout + p.stderr


def main():
    build = sys.argv[1]
    jobs = int(sys.argv[2]) if len(sys.argv) > 2 else os.cpu_count() or 1
    with open(os.path.join(build, "compile_commands.json")) as f:
        entries = json.load(f)
    if not entries:
        sys.exit(f"clang_check: no compile commands in {build}/compile_commands.json")
    failed = 0
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        for path, rc, text in pool.map(syntax_only, entries):
            if rc != 0 or text.strip():
                print(f"--- {os.path.relpath(path)} (exit {rc})\n{text}", flush=True)
                failed += rc != 0
    print(f"clang_check: {len(entries)} translation units, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
