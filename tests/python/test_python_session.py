# SPDX-License-Identifier: GPL-3.0-or-later
"""The Python session of docs/figures.md ("A session: run in-process, plot from DataFrames"),
run as written in a temporary directory: it must run, print the run and write its figure."""

import contextlib
import importlib
import io
import os
import re
import tempfile
import unittest

import support

try:
    for _name in ("ringfrag._native", "pandas", "matplotlib"):
        importlib.import_module(_name)  # only whether it is there
    MISSING = None
except ImportError as error:
    MISSING = str(error)

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def session_code():
    with open(os.path.join(ROOT, "docs", "figures.md"), encoding="utf-8") as f:
        text = f.read()
    match = re.search(r"<!-- session \(begin\) -->\n```python\n(.*?)```\n<!-- session \(end\) -->",
                      text, re.S)
    if match is None:
        raise AssertionError("docs/figures.md: no session block between its markers")
    return match.group(1)


@unittest.skipIf(MISSING, f"the session needs ringfrag._native, pandas and matplotlib: {MISSING}")
class PythonSessionDoc(unittest.TestCase):
    def test_the_session_runs_as_written(self):
        code = session_code()
        cwd = os.getcwd()
        with tempfile.TemporaryDirectory(dir=support.scratch()) as tmp:
            os.chdir(tmp)
            self.addCleanup(os.chdir, cwd)
            printed = io.StringIO()
            with contextlib.redirect_stdout(printed):
                exec(compile(code, "docs/figures.md (session)", "exec"), {"__name__": "session"})
            text = printed.getvalue()
            self.assertRegex(text, r"<Run None: dem, \d+ cells, \d+ fragments, ended by")
            self.assertIn("strain_rate_normalized", text)
            self.assertGreater(os.path.getsize(os.path.join("out", "session", "fragments.png")), 10000)


if __name__ == "__main__":
    unittest.main()
