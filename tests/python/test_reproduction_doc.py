# SPDX-License-Identifier: GPL-3.0-or-later
"""docs/reproduction.md holds the tables that ringfrag.screening, ringfrag.reproduction and
ringfrag.finite_size print for the committed campaigns: a change of a rule, a fit or a campaign
that moves a number fails here until the doc's generated regions are regenerated (the commands
are in the doc)."""

import os
import unittest

from ringfrag import finite_size, reproduction, screening

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
CAMPAIGNS = [os.path.join("docs", "campaigns", f"reference_r{r}") for r in (30, 60, 120)]
SCREENING = os.path.join("docs", "campaigns", "screening_r30")


def _region(text, tool):
    begin = f"<!-- generated: python3 -m ringfrag.{tool} (begin) -->\n"
    start = text.index(begin) + len(begin)
    return text[start:text.index("<!-- generated (end) -->", start)]


class ReproductionDocTest(unittest.TestCase):
    def setUp(self):
        self.cwd = os.getcwd()
        os.chdir(ROOT)  # the campaigns are named relative to the checkout, as in the doc
        self.addCleanup(os.chdir, self.cwd)
        with open(os.path.join("docs", "reproduction.md"), encoding="utf-8") as f:
            self.doc = f.read()

    def test_the_claims_table_is_the_tools_output(self):
        table = reproduction.markdown(reproduction.check(CAMPAIGNS))
        self.assertEqual(_region(self.doc, "reproduction"), table)

    def test_the_screening_table_is_the_tools_output(self):
        table = screening.markdown(screening.screen([SCREENING]))
        self.assertEqual(_region(self.doc, "screening"), table)
        with open(os.path.join(SCREENING, "screening.md"), encoding="utf-8") as f:
            self.assertEqual(f.read(), table)

    def test_the_finite_size_table_is_the_tools_output(self):
        table = finite_size.markdown(finite_size.study(CAMPAIGNS))
        self.assertEqual(_region(self.doc, "finite_size"), table)


if __name__ == "__main__":
    unittest.main()
