#!/usr/bin/env python3
"""Checks that the generator fingerprint (codegen/CMakeLists.txt, ISD_GENERATOR_SOURCES) covers the
emitter: every object of the project's archives that a program calling only emit_network_file()
links (read from its linker map), and every project header that a listed file includes, must be in
the list. Exit 0 when covered, 1 naming each missing file.

Usage: check_fingerprint.py --map FILE --root DIR --list FILE
"""
import argparse
import os
import re
import sys

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*"([^"]+)"', re.M)
# Where a project include resolves, after the including file's own folder. support/ is outside the
# fingerprint by design (bounded file reading: it does not change what is emitted).
INCLUDE_DIRS = ["synth/include", "codegen/include", "core/include"]
SOURCE_DIRS = {"libisd_codegen.a": "codegen/src", "libisd_synth.a": "synth/src"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--map", required=True)
    ap.add_argument("--root", required=True)
    ap.add_argument("--list", required=True)
    a = ap.parse_args()
    root = os.path.realpath(a.root)
    with open(a.list, encoding="utf-8") as f:
        listed = {os.path.relpath(os.path.realpath(p.strip()), root) for p in f.read().split(";") if p.strip()}
    with open(a.map, encoding="utf-8", errors="replace") as f:
        text = f.read()
    members = set(re.findall(r"(libisd_(?:codegen|synth)\.a)\(([A-Za-z0-9_]+\.cpp)\.o\)", text))
    if not members:
        sys.exit("fingerprint: no member of libisd_codegen.a or libisd_synth.a in " + a.map)
    missing = []
    for lib, obj in sorted(members):
        rel = os.path.join(SOURCE_DIRS[lib], obj)
        if rel not in listed:
            missing.append(f"{rel} (linked by emit_network_file())")
    for rel in sorted(listed):
        path = os.path.join(root, rel)
        if not rel.endswith((".cpp", ".h", ".hpp")) or not os.path.exists(path):
            continue
        with open(path, encoding="utf-8", errors="replace") as f:
            for inc in INCLUDE_RE.findall(f.read()):
                for base in [os.path.dirname(rel)] + INCLUDE_DIRS:
                    cand = os.path.normpath(os.path.join(base, inc))
                    if os.path.exists(os.path.join(root, cand)):
                        if cand not in listed:
                            missing.append(f"{cand} (included by {rel})")
                        break
    for m in missing:
        print("fingerprint: not covered: " + m)
    print(f"fingerprint: {len(listed)} files listed, {len(members)} objects linked, {len(missing)} missing")
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
