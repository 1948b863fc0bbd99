#!/usr/bin/env python3
"""Runs a Markdown page's shell blocks as a newcomer would: in order, in an empty folder, with the
built `isd` first on PATH, and fails on the first command that exits non-zero (naming it and its
line in the page). Python blocks run too, with the built module on PYTHONPATH.

A block is skipped when the line before its opening fence is `<!-- not run: REASON -->` (the quick
start's own commands, a build by hand): the reason is printed, so a skip is visible.

usage: run_blocks.py PAGE.md --isd BUILD/cli/isd [--python-path BUILD/python --python EXE] [--timeout S]
"""
import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile


def blocks(text):
    """(language, first line number, body, skip reason or None) for each fenced block."""
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        m = re.match(r"^```(\w*)\s*$", lines[i])
        if not m:
            i += 1
            continue
        lang, start = m.group(1), i + 1
        skip = None
        if i > 0:
            s = re.match(r"^<!-- not run: (.+) -->$", lines[i - 1].strip())
            if s:
                skip = s.group(1)
        j = i + 1
        while j < len(lines) and not lines[j].startswith("```"):
            j += 1
        yield lang, start + 1, "\n".join(lines[start:j]), skip
        i = j + 1


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("page")
    ap.add_argument("--isd", required=True)
    ap.add_argument("--python-path", default="")
    ap.add_argument("--python", default=sys.executable, help="the interpreter the module was built for")
    ap.add_argument("--timeout", type=float, default=1200)
    a = ap.parse_args()
    page = os.path.abspath(a.page)
    text = open(page, encoding="utf-8").read()
    work = tempfile.mkdtemp(prefix="isd-readme-")
    env = dict(os.environ)
    bindir = os.path.join(work, ".bin")
    os.mkdir(bindir)
    os.symlink(os.path.abspath(a.isd), os.path.join(bindir, "isd"))
    env["PATH"] = bindir + os.pathsep + env.get("PATH", "")
    env["ISD_CACHE_DIR"] = os.path.join(work, ".cache")
    if a.python_path:
        env["PYTHONPATH"] = os.path.abspath(a.python_path)
    ran = skipped = 0
    try:
        for lang, line, body, skip in blocks(text):
            if lang not in ("sh", "python"):
                continue
            where = f"{os.path.basename(page)}:{line}"
            if skip:
                print(f"{where}: {lang} block not run: {skip}")
                skipped += 1
                continue
            if lang == "python" and not a.python_path:
                print(f"{where}: python block not run: the Python module is not built")
                skipped += 1
                continue
            if lang == "sh":
                # Each command's line in the page, for the message: bash reports $LINENO of the block.
                # The body's first line is the script's third: page line = $LINENO + line - 3.
                script = ("set -eo pipefail\n"
                          f"trap 'echo \"{os.path.basename(page)}:$((LINENO + {line - 3})): failed (exit $?): "
                          "$BASH_COMMAND\" >&2' ERR\n" + body + "\n")
                cmd = ["bash", "-c", script]
            else:
                cmd = [a.python, "-c", body]
            print(f"{where}: running the {lang} block ({body.count(chr(10)) + 1} lines)", flush=True)
            r = subprocess.run(cmd, cwd=work, env=env, timeout=a.timeout, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
            if r.returncode != 0:
                sys.stderr.write(r.stderr[-4000:])
                print(f"{where}: the {lang} block failed (exit {r.returncode})")
                return 1
            ran += 1
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{os.path.basename(page)}: {ran} blocks ran, {skipped} not run")
    return 0 if ran > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
