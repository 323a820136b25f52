#!/usr/bin/env python3
"""Checks bpmcal's dependency rules: every #include and every target_link_libraries entry
must follow an arrow of the allowed graph.

The graph is written once, in docs/architecture.md, in the fenced block that starts with
```layering (one row per module: `folder -> allowed folders and external libraries`).
This script only knows how to read the tree; it holds no rules of its own except the two
tables below that name external libraries (which include prefix or CMake target is which
library) and the include root of the generated protobuf headers.

Usage: check-layering.py [--root DIR]     exit 0: all arrows allowed; 1: violations (listed);
                                          2: the graph or the tree cannot be read.
Python 3 standard library only.
"""

import argparse
import os
import re
import sys

# Include prefixes of external libraries (quoted or angle-bracket includes). A header not
# matched here and not under a module folder is a system/standard header and is not checked.
EXTERNAL_INCLUDES = [
    ("absl/", "absl"),
    ("google/protobuf/", "protobuf"),
    ("grpcpp/", "gRPC"),
    ("grpc/", "gRPC"),
    ("spdlog/", "spdlog"),
    ("omp.h", "OpenMP"),
    ("sqlite3.h", "SQLite"),
    ("openssl/", "OpenSSL"),
    ("nlopt", "NLopt"),
    ("gtest/", "GTest"),
    ("gmock/", "GTest"),
    ("Eigen/", "Eigen"),
    ("cuda", "CUDA"),
    ("httplib.h", "cpp-httplib"),
]
# Generated protobuf headers are included as "bpmcal/v1/<name>.pb.h"; they belong to proto/.
PROTO_INCLUDE_ROOT = "bpmcal/v1/"

# CMake link items of external libraries (exact names, or a prefix ending in "::").
EXTERNAL_TARGETS = [
    ("absl::", "absl"),
    ("protobuf::", "protobuf"),
    ("PkgConfig::GRPCPP", "gRPC"),
    ("${GRPCPP_REFLECTION_LIB}", "gRPC"),
    ("spdlog::", "spdlog"),
    ("OpenMP::", "OpenMP"),
    ("SQLite::", "SQLite"),
    ("OpenSSL::", "OpenSSL"),
    ("NLopt::", "NLopt"),
    ("nlopt", "NLopt"),
    ("${NLOPT_LIBRARIES}", "NLopt"),
    ("GTest::", "GTest"),
    ("Threads::", "Threads"),
    ("Eigen3::", "Eigen"),
    ("CUDA::", "CUDA"),
    ("PkgConfig::HTTPLIB", "cpp-httplib"),
]
LINK_KEYWORDS = {"PUBLIC", "PRIVATE", "INTERFACE", "debug", "optimized", "general"}
SOURCE_EXTS = (".h", ".hpp", ".cc", ".cpp", ".cu", ".cuh")
SKIP_DIRS = {".git", "build", ".cache"}

INCLUDE_RE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*([<"])([^>"]+)[>"]', re.M)
TARGET_DEF_RE = re.compile(r"\badd_(?:library|executable)\s*\(\s*([A-Za-z0-9_.+-]+)")
LINK_RE = re.compile(r"\btarget_link_libraries\s*\(([^)]*)\)", re.S)


class Graph:
    def __init__(self, rows):
        self.rows = rows  # module folder -> set of allowed names ("*" = anything)

    def module_of(self, relpath):
        """Longest module folder that is a prefix of relpath, or None."""
        best = None
        for m in self.rows:
            if relpath == m or relpath.startswith(m + "/"):
                if best is None or len(m) > len(best):
                    best = m
        return best

    def allowed(self, src, dst):
        if src == dst:
            return True
        allow = self.rows[src]
        return "*" in allow or dst in allow  # only listed arrows; nothing is transitive


def parse_graph(doc_path):
    try:
        text = open(doc_path, encoding="utf-8").read()
    except OSError as e:
        print(f"check-layering: cannot read the graph: {doc_path}: {e}", file=sys.stderr)
        sys.exit(2)
    m = re.search(r"^```layering\s*\n(.*?)^```", text, re.M | re.S)
    if not m:
        print(f"check-layering: {doc_path}: no ```layering block (the allowed graph)",
              file=sys.stderr)
        sys.exit(2)
    rows = {}
    for n, line in enumerate(m.group(1).splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        if "->" not in line:
            print(f"check-layering: {doc_path}: layering row {n}: expected 'folder -> deps'",
                  file=sys.stderr)
            sys.exit(2)
        lhs, rhs = line.split("->", 1)
        rows[lhs.strip().rstrip("/")] = set(rhs.split())
    if "proto" not in rows:
        print(f"check-layering: {doc_path}: the graph has no 'proto' row", file=sys.stderr)
        sys.exit(2)
    return Graph(rows)


def walk(root):
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = sorted(d for d in dirnames if d not in SKIP_DIRS and not d.startswith("build"))
        for f in sorted(filenames):
            yield os.path.relpath(os.path.join(dirpath, f), root).replace(os.sep, "/")


def include_target(graph, inc, kind):
    """Module or external library an include refers to; None for a standard header."""
    if inc.startswith(PROTO_INCLUDE_ROOT):
        return "proto"
    if kind == '"':
        mod = graph.module_of(inc)
        if mod is not None and "/" in inc:
            return mod
    for prefix, lib in EXTERNAL_INCLUDES:
        if inc.startswith(prefix):
            return lib
    return None


def link_target(item, defined):
    if item in defined:
        return defined[item]
    for prefix, lib in EXTERNAL_TARGETS:
        if item == prefix or (prefix.endswith("::") and item.startswith(prefix)):
            return lib
    return None


def check(root, doc_rel="docs/architecture.md"):
    graph = parse_graph(os.path.join(root, doc_rel))
    errors = []
    files = list(walk(root))
    cmake_files = [f for f in files if os.path.basename(f) == "CMakeLists.txt"]
    sources = [f for f in files if f.endswith(SOURCE_EXTS)]

    def module_or_error(rel):
        mod = graph.module_of(rel)
        top = rel.split("/", 1)[0]
        if mod is None and top in {r.split("/", 1)[0] for r in graph.rows}:
            errors.append(f"{rel}: its folder has no row in {doc_rel} (add one to the "
                          "```layering block)")
        return mod

    for rel in sources:
        src = module_or_error(rel)
        if src is None:
            continue
        text = open(os.path.join(root, rel), encoding="utf-8", errors="replace").read()
        for mt in INCLUDE_RE.finditer(text):
            kind, inc = mt.group(1), mt.group(2)
            dst = include_target(graph, inc, kind)
            if dst is None or graph.allowed(src, dst):
                continue
            line = text.count("\n", 0, mt.start()) + 1
            errors.append(f"{rel}:{line}: #include \"{inc}\": {src} -> {dst} is not an "
                          f"allowed arrow ({doc_rel}: {src} -> "
                          f"{' '.join(sorted(graph.rows[src])) or '(nothing)'})")

    # Targets: where each project target is defined -> its module.
    defined = {}
    cmake_text = {}
    for rel in cmake_files:
        text = open(os.path.join(root, rel), encoding="utf-8", errors="replace").read()
        text = re.sub(r"#[^\n]*", "", text)
        cmake_text[rel] = text
        mod = graph.module_of(os.path.dirname(rel) or ".")
        for mt in TARGET_DEF_RE.finditer(text):
            if "$" not in mt.group(1) and mod is not None:
                defined[mt.group(1)] = mod
    for rel, text in cmake_text.items():
        src = graph.module_of(os.path.dirname(rel))
        if src is None:
            continue
        for mt in LINK_RE.finditer(text):
            items = mt.group(1).split()[1:]  # first word: the target being linked
            for item in items:
                if item in LINK_KEYWORDS or item.startswith("$<"):
                    continue
                dst = link_target(item, defined)
                if dst is None:
                    if item.startswith("${"):
                        continue  # an unresolved variable (e.g. a foreach loop name)
                    line = text.count("\n", 0, mt.start()) + 1
                    errors.append(f"{rel}:{line}: links '{item}', which is neither a target "
                                  "of this tree nor a library named in EXTERNAL_TARGETS of "
                                  "scripts/check-layering.py")
                    continue
                if not graph.allowed(src, dst):
                    line = text.count("\n", 0, mt.start()) + 1
                    errors.append(f"{rel}:{line}: links {item}: {src} -> {dst} is not an "
                                  f"allowed arrow ({doc_rel}: {src} -> "
                                  f"{' '.join(sorted(graph.rows[src])) or '(nothing)'})")
    return errors, len(sources), len(cmake_files)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(__file__), ".."))
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    errors, n_src, n_cmake = check(root)
    if errors:
        print(f"check-layering: {len(errors)} forbidden or unknown arrow(s):", file=sys.stderr)
        for e in errors:
            print("  " + e, file=sys.stderr)
        return 1
    print(f"check-layering: OK ({n_src} sources, {n_cmake} CMakeLists.txt)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
