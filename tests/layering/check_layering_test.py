#!/usr/bin/env python3
"""Tests of scripts/check-layering.py on tiny fake trees (stdlib unittest).

Each case writes a docs/architecture.md with a ```layering block and a few sources and
CMakeLists.txt, runs the checker as a program and asserts its exit code and message.
"""

import os
import subprocess
import sys
import tempfile
import unittest

SCRIPT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                      "check-layering.py")

GRAPH = """# fake
```layering
proto   -> protobuf
lib     -> proto absl
app     -> lib proto absl
```
"""


class CheckLayeringTest(unittest.TestCase):
    def make_tree(self, files):
        root = tempfile.mkdtemp(prefix="layering-test-")
        self.addCleanup(lambda: subprocess.run(["rm", "-rf", root], check=False))
        for rel, text in files.items():
            path = os.path.join(root, rel)
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(path, "w", encoding="utf-8") as f:
                f.write(text)
        return root

    def run_check(self, root):
        p = subprocess.run([sys.executable, SCRIPT, "--root", root], capture_output=True,
                           text=True, check=False)
        return p.returncode, p.stdout + p.stderr

    def base(self):
        return {
            "docs/architecture.md": GRAPH,
            "lib/lib.h": '#include "absl/status/status.h"\n#include "bpmcal/v1/scene.pb.h"\n',
            "lib/CMakeLists.txt": "add_library(fake_lib STATIC lib.cc)\n"
                                  "target_link_libraries(fake_lib PUBLIC absl::status)\n",
            "app/main.cc": '#include <vector>\n#include "lib/lib.h"\n',
            "app/CMakeLists.txt": "add_executable(fake_app main.cc)\n"
                                  "target_link_libraries(fake_app PRIVATE fake_lib)\n",
        }

    def test_allowed_tree_passes(self):
        code, out = self.run_check(self.make_tree(self.base()))
        self.assertEqual(code, 0, out)
        self.assertIn("OK (2 sources, 2 CMakeLists.txt)", out)

    def test_forbidden_include_fails_naming_file_line_and_arrow(self):
        files = self.base()
        files["lib/bad.cc"] = '// lib must not know the app\n#include "app/main.h"\n'
        code, out = self.run_check(self.make_tree(files))
        self.assertEqual(code, 1, out)
        self.assertIn('lib/bad.cc:2: #include "app/main.h": lib -> app is not an allowed arrow',
                      out)

    def test_forbidden_external_include_fails(self):
        files = self.base()
        files["lib/omp_user.cc"] = "#include <omp.h>\n"
        code, out = self.run_check(self.make_tree(files))
        self.assertEqual(code, 1, out)
        self.assertIn("lib -> OpenMP is not an allowed arrow", out)

    def test_forbidden_link_fails(self):
        files = self.base()
        files["lib/CMakeLists.txt"] += ("add_library(fake_lib2 STATIC x.cc)\n"
                                        "target_link_libraries(fake_lib2\n  PRIVATE fake_app)\n")
        code, out = self.run_check(self.make_tree(files))
        self.assertEqual(code, 1, out)
        self.assertIn("lib/CMakeLists.txt:4: links fake_app: lib -> app", out)

    def test_unknown_link_item_fails(self):
        files = self.base()
        files["app/CMakeLists.txt"] += "target_link_libraries(fake_app PRIVATE mystery_lib)\n"
        code, out = self.run_check(self.make_tree(files))
        self.assertEqual(code, 1, out)
        self.assertIn("links 'mystery_lib', which is neither a target", out)

    def test_folder_without_row_fails(self):
        files = self.base()
        files["lib/sub/x.cc"] = "int x;\n"  # covered by 'lib' (longest prefix): fine
        files["tools/y.cc"] = "int y;\n"    # top-level folder not in the graph: not checked
        code, out = self.run_check(self.make_tree(files))
        self.assertEqual(code, 0, out)
        graph = GRAPH.replace("lib     -> proto absl\n", "lib/core -> proto absl\n")
        files["docs/architecture.md"] = graph
        code, out = self.run_check(self.make_tree(files))
        self.assertEqual(code, 1, out)
        self.assertIn("lib/lib.h: its folder has no row", out)

    def test_missing_graph_is_exit_2(self):
        files = self.base()
        files["docs/architecture.md"] = "no graph here\n"
        code, out = self.run_check(self.make_tree(files))
        self.assertEqual(code, 2, out)
        self.assertIn("no ```layering block", out)


if __name__ == "__main__":
    unittest.main()
