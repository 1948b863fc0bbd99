#!/usr/bin/env python3
"""Checks the build against the dependency table of docs/architecture.md.

Inputs: the table (the rows of the "Who may depend on whom" section), and a description of the
build's targets that CMake writes at configure time (tests/architecture/CMakeLists.txt): each
target's sources, include directories and direct link libraries. Every `#include` of every source
and public header of a target, and every library it links, must resolve to the target itself, to a
target or library its row allows, or to the C/C++ standard library and POSIX. A target that the
table does not list is an error too: a new arrow, or a new room, is a visible change of the table.

Every source file has one home: a file that two targets compile (a second copy of another
target's code, rather than a link to it) is a violation too.

Exit status 0 when the build keeps to the table, 1 with one line per violation otherwise.
"""
import argparse
import json
import os
import re
import sys

# Libraries outside the project: how they appear as link items and as include prefixes.
EXTERNAL = {
    "GiNaC": {"links": ["PkgConfig::GINAC", "ginac", "cln"], "includes": ["ginac/", "cln/"]},
    "Eigen": {"links": ["Eigen3::Eigen"], "includes": ["Eigen/", "unsupported/Eigen/"]},
    "Ceres": {"links": ["Ceres::ceres", "ceres"], "includes": ["ceres/"]},
    "pagmo2": {"links": ["Pagmo::pagmo"], "includes": ["pagmo/"]},
    "CLI11": {"links": ["CLI11::CLI11"], "includes": ["CLI/"]},
    "nlohmann_json": {"links": ["nlohmann_json::nlohmann_json"], "includes": ["nlohmann/"]},
    "OpenSSL": {"links": ["OpenSSL::Crypto", "OpenSSL::SSL"], "includes": ["openssl/"]},
    "Threads": {"links": ["Threads::Threads", "pthread"], "includes": []},
    "dl": {"links": ["dl"], "includes": ["dlfcn.h"]},
    "MPI": {"links": ["MPI::MPI_CXX", "MPI::MPI_C"], "includes": ["mpi.h"]},
    "SUNDIALS": {"links": ["SUNDIALS::cvode", "SUNDIALS::nvecserial", "SUNDIALS::sunmatrixdense",
                          "SUNDIALS::sunlinsoldense"], "includes": ["sundials/", "cvode/", "nvector/", "sunmatrix/", "sunlinsol/"]},
    "pybind11": {"links": ["pybind11::module", "pybind11::headers", "pybind11::embed", "pybind11::lto",
                           "pybind11::thin_lto", "pybind11::opt_size", "pybind11::windows_extras"],
                 "includes": ["pybind11/"]},
    "Python3": {"links": ["Python3::Module", "Python3::Python", "Python3::NumPy"], "includes": ["Python.h"]},
}
# Interface targets that carry compiler flags only: every target may use them.
FLAG_TARGETS = {"isd_warnings", "isd_fast", "isd_native"}


def parse_table(path):
    """Rows of the markdown table under '## Who may depend on whom': target -> {headers, uses}."""
    rows = {}
    in_section = False
    with open(path, encoding="utf-8") as f:
        for line in f:
            if line.startswith("## "):
                in_section = line.strip() == "## Who may depend on whom"
                continue
            if not in_section or not line.startswith("|"):
                continue
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            if len(cells) < 4 or cells[0] in ("target",) or set(cells[0]) <= set("-: "):
                continue
            names = re.findall(r"`([^`]+)`", cells[0])
            if not names:
                continue
            headers = re.findall(r"`([^`]+)`", cells[2])
            uses = re.findall(r"`([^`]+)`", cells[3])
            for name in names:
                rows[name] = {"headers": headers, "uses": set(uses)}
    if not rows:
        raise SystemExit(f"architecture: no table rows found in {path}")
    return rows


INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)


def includes_of(path):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read()
    except OSError as e:
        raise SystemExit(f"architecture: cannot read {path}: {e}")
    return [(m.group(1), m.group(2)) for m in INCLUDE_RE.finditer(text)]


def owner_of_header(inc, rows):
    """The target whose public headers hold `inc` (longest matching prefix), or None."""
    best, best_len = None, -1
    for target, row in rows.items():
        for h in row["headers"]:
            if (inc == h or (h.endswith("/") and inc.startswith(h))) and len(h) > best_len:
                best, best_len = target, len(h)
    return best


def external_of_include(inc):
    for lib, spec in EXTERNAL.items():
        for p in spec["includes"]:
            if inc == p or (p.endswith("/") and inc.startswith(p)):
                return lib
    return None


def external_of_link(item):
    for lib, spec in EXTERNAL.items():
        if item in spec["links"]:
            return lib
    return None


def clean_link_item(item):
    item = item.strip()
    m = re.fullmatch(r"\$<LINK_ONLY:(.*)>", item)
    if m:
        item = m.group(1)
    return item


def check(rows, targets, source_root):
    violations = []
    all_names = set(rows) | set(EXTERNAL)
    for name, row in rows.items():
        for u in row["uses"]:
            if u not in all_names:
                violations.append(f"table: row {name} names unknown dependency `{u}`")
    for t in targets:
        name = t["name"]
        if name in FLAG_TARGETS or not t.get("table", True):
            continue
        if name not in rows:
            violations.append(f"{name}: target is not in the table of docs/architecture.md")
            continue
        allowed = rows[name]["uses"] | {name}
        if "everything" in allowed:
            continue
        for raw in t["links"]:
            item = clean_link_item(raw)
            if not item or item in FLAG_TARGETS or item.startswith("-"):
                continue
            dep = item if item in rows else external_of_link(item)
            if dep is None:
                violations.append(f"{name}: links `{item}`, which the table does not know")
            elif dep not in allowed:
                violations.append(f"{name}: links `{item}` ({dep}), not allowed by its row")
        files = list(t["sources"])
        # The target's public headers are part of it too.
        for inc_dir in t["include_dirs"]:
            if not inc_dir.startswith(source_root):
                continue
            for h in rows[name]["headers"]:
                p = os.path.join(inc_dir, h)
                if os.path.isfile(p):
                    files.append(p)
                elif h.endswith("/") and os.path.isdir(p):
                    for dp, _, fns in os.walk(p):
                        files += [os.path.join(dp, fn) for fn in fns if fn.endswith((".h", ".hpp"))]
        seen = set()
        stack = list(files)
        while stack:
            f = stack.pop()
            if f in seen or not os.path.isfile(f):
                continue
            seen.add(f)
            for kind, inc in includes_of(f):
                local = os.path.join(os.path.dirname(f), inc)
                if kind == '"' and os.path.isfile(local) and not inc.startswith("isd/"):
                    stack.append(os.path.normpath(local))  # a private header: check what it includes
                    continue
                dep = owner_of_header(inc, rows) or external_of_include(inc)
                if dep is None:
                    if kind == '"' and not inc.startswith("isd/"):
                        # A header the build generates or finds on an include path of the target.
                        continue
                    if inc.startswith("isd/"):
                        violations.append(f"{name}: {os.path.relpath(f, source_root)} includes "
                                          f"<{inc}>, which no row of the table owns")
                    continue  # the standard library or POSIX
                if dep not in allowed:
                    violations.append(f"{name}: {os.path.relpath(f, source_root)} includes <{inc}> "
                                      f"({dep}), not allowed by its row")
    return violations


def shared_sources(targets):
    """One line per C/C++ source file that more than one target compiles."""
    homes = {}
    for t in targets:
        if t.get("second_compilation"):
            continue  # a deliberate second build (its CMake target says why)
        for src in t["sources"]:
            if src.endswith((".c", ".cc", ".cpp", ".cxx")):
                homes.setdefault(os.path.normpath(src), []).append(t["name"])
    return [f"{src} is compiled into {len(names)} targets ({', '.join(sorted(names))}): give it one "
            f"home and link that target" for src, names in sorted(homes.items()) if len(names) > 1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--table", required=True, help="docs/architecture.md")
    ap.add_argument("--targets", required=True, help="JSON written by CMake at configure time")
    ap.add_argument("--source-root", required=True)
    ap.add_argument("--extra-source", action="append", default=[], metavar="TARGET=FILE",
                    help="pretend FILE is a source of TARGET (the checker's own tests)")
    ap.add_argument("--extra-link", action="append", default=[], metavar="TARGET=ITEM",
                    help="pretend TARGET links ITEM (the checker's own tests)")
    a = ap.parse_args()
    rows = parse_table(a.table)
    with open(a.targets, encoding="utf-8") as f:
        targets = json.load(f)
    by_name = {t["name"]: t for t in targets}
    for spec in a.extra_source:
        tname, path = spec.split("=", 1)
        by_name[tname]["sources"].append(os.path.abspath(path))
    for spec in a.extra_link:
        tname, item = spec.split("=", 1)
        by_name[tname]["links"].append(item)
    root = os.path.abspath(a.source_root)
    violations = check(rows, targets, root)
    violations += [v.replace(root + os.sep, "") for v in shared_sources(targets)]
    for v in violations:
        print("architecture violation: " + v)
    print(f"architecture: {len(targets)} targets, {len(violations)} violation(s)")
    return 1 if violations else 0


if __name__ == "__main__":
    sys.exit(main())
