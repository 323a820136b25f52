"""Every "physics.md §N" (or "physics.md N.M") a source file or doc cites names a section that
docs/physics.md has, so the repository's references resolve without outside files.
Usage: docs_refs_test.py REPO_ROOT"""
import os
import re
import sys

root = sys.argv[1]
doc = open(os.path.join(root, "docs", "physics.md"), encoding="utf-8").read()
sections = set(re.findall(r"^#{2,3} (\d+(?:\.\d+)?)\.? ", doc, flags=re.M))
assert {"1", "2", "2.1", "2.2", "2.3", "2.4", "2.5", "3", "4", "5"} <= sections, sections

cite = re.compile(r"physics\.md(?:,)?\s*(?:§\s*)?(\d+(?:\.\d+)?)(?:\s*[–-]\s*(\d+(?:\.\d+)?))?")
missing, count = [], 0
for folder in ("solver", "server", "worker", "client", "common", "proto", "tests", "docs",
               "examples", "bench"):
    for dirpath, _, files in os.walk(os.path.join(root, folder)):
        for name in files:
            if not name.endswith((".cc", ".h", ".cu", ".cuh", ".proto", ".md", ".txt", ".py")):
                continue
            path = os.path.join(dirpath, name)
            text = open(path, encoding="utf-8", errors="replace").read()
            for m in cite.finditer(text):
                for ref in filter(None, m.groups()):
                    count += 1
                    if ref not in sections:
                        missing.append(f"{os.path.relpath(path, root)}: physics.md {ref}")
for line in missing:
    print("FAIL: no such section in docs/physics.md:", line)
if missing:
    sys.exit(1)
print(f"PASS: {count} citations of physics.md resolve to {len(sections)} sections")
