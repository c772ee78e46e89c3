# SPDX-License-Identifier: GPL-3.0-or-later
"""ringfrag.reproduction: each claim's rule gives "reproduced" on a synthetic campaign made to
satisfy the reference study, "not reproduced" on one made to contradict it, "undecided" where
the campaign lacks the numbers, and bad directories are refused naming them."""

import csv
import json
import os
import shutil
import tempfile
import unittest

from ringfrag import reproduction
from ringfrag.finite_size import StudyError

POINT_COLUMNS = ["thickness", "strain_rate", "fraction_broken", "number_fraction_spanning",
                 "number_fraction_spanning_se", "S", "S_se"]


def _entry(thickness, rate_c, rate_sc, rate_f, alpha, tau, taus, mus):
    """A per_thickness entry: rates with a 5 % bootstrap error and a 1.1 bracket; per-rate τ
    (rate, τ) and Weibull shapes (rate, μ) as points."""
    def rate(name, value):
        return {name: value, f"{name}_uncertainty": {"standard_error": 0.05 * value if value
                                                     else None},
                f"{name}_bracket": {"ratio": 1.1 if value else None}}

    entry = {"thickness": thickness, "alpha": {"value": alpha, "error": 0.01},
             "tau_planar": {"value": tau, "error": 0.02, "verdict": "power law"}}
    for name, value in (("rate_c", rate_c), ("rate_sc", rate_sc), ("rate_f", rate_f),
                        ("rate_s", 3.0)):
        entry.update(rate(name, value))
    points = {}
    for r, t in taus:
        points.setdefault(r, {"strain_rate": r})["tau"] = t
    for r, m in mus:
        points.setdefault(r, {"strain_rate": r}).update(
            {"weibull_mu": {"value": m, "error": 0.1}, "spanning_mass": {"n": 100}})
    entry["points"] = [points[r] for r in sorted(points)]
    return entry


def _campaign(root, name, entries, nu, rows):
    path = os.path.join(root, name)
    os.makedirs(os.path.join(path, "tables"))
    with open(os.path.join(path, "sweep.toml"), "w", encoding="utf-8") as f:
        f.write("[ring]\nR = 60.0\n")
    with open(os.path.join(path, "summary.json"), "w", encoding="utf-8") as f:
        json.dump({"per_thickness": entries, "nu_collapse": {"value": nu[0], "error": 0.02},
                   "nu_direct": {"value": nu[1], "error": 0.05}}, f)
    with open(os.path.join(path, "tables", "points.csv"), "w", newline="",
              encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(POINT_COLUMNS)
        writer.writerows(rows)
    return path


def _rows(thicknesses, spanning, s_top):
    rows = []
    for t in thicknesses:
        rows.append([t, 0.001, 0.0, 1.0, 0.0, 1.0, 0.0])
        # half the rings intact just above the threshold: not the rate that counts (its share
        # would turn either verdict)
        rows.append([t, 0.0016, 0.5, 0.1 if spanning > 0.5 else 1.0, 0.0, 1.0, 0.0])
        rows.append([t, 0.002, 1.0, spanning, 0.01, 0.99, 0.001])
        rows.append([t, 5.0, 1.0, 0.0, 0.0, s_top, 0.005])
    return rows


def _verdicts(path):
    result = reproduction.check([path])
    return {c["claim"]: c["results"][0]["verdict"] for c in result["claims"]}


class ReproductionTest(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="ringfrag-reproduction-")
        self.addCleanup(shutil.rmtree, self.root, ignore_errors=True)

    def test_a_campaign_like_the_reference_study_reproduces_every_claim(self):
        entries = [
            _entry(0.05, 0.0015, 0.8, 2.0, 0.67, 1.52, [(1.0, 2.0), (2.0, 1.8), (4.0, 1.6)],
                   [(0.002, 3.0), (0.01, 3.1), (0.1, 2.9)]),
            _entry(0.2, 0.0016, 0.1, 0.15, 0.65, 1.49, [(0.2, 2.1), (0.5, 1.9), (1.0, 1.7)],
                   [(0.002, 3.0), (0.01, 3.2), (0.05, 3.1)]),
            _entry(1.0, 0.0015, None, None, 0.4, 1.51, [(0.1, 2.2), (1.0, 1.9), (4.0, 1.6)],
                   []),
        ]
        path = _campaign(self.root, "good", entries, (0.5, 0.55),
                         _rows([0.05, 0.2, 1.0], 0.95, 0.01))
        verdicts = _verdicts(path)
        self.assertEqual(set(verdicts), {c[0] for c in reproduction.CLAIMS})
        for claim, verdict in verdicts.items():
            self.assertEqual(verdict, "reproduced", claim)

    def test_a_contradicting_campaign_reproduces_none(self):
        entries = [
            # threshold rising sixfold, crossover and its end rising, alpha far from 2/3, tau
            # rising and far from 3/2, Weibull shapes scattered
            _entry(0.05, 0.0015, 0.05, 0.2, 1.2, 2.5, [(0.1, 1.0), (1.0, 2.0), (4.0, 3.0)],
                   [(0.002, 1.0), (0.005, 3.0), (0.02, 5.0)]),
            _entry(0.2, 0.01, 0.5, 10.0, 1.3, 2.6, [(1.0, 1.0), (2.0, 2.0), (4.0, 3.0)],
                   [(0.02, 6.0), (0.1, 9.0), (0.3, 12.0)]),
        ]
        path = _campaign(self.root, "bad", entries, (-0.3, -0.4),
                         _rows([0.05, 0.2], 0.3, 0.6))
        for claim, verdict in _verdicts(path).items():
            self.assertEqual(verdict, "not reproduced", claim)

    def test_a_campaign_without_the_numbers_is_undecided(self):
        entries = [_entry(0.05, None, None, None, None, None, [], [])]
        path = _campaign(self.root, "empty", entries, (None, None), [])
        for claim, verdict in _verdicts(path).items():
            self.assertEqual(verdict, "undecided", claim)

    def test_main_writes_the_table_and_refuses_a_bad_directory(self):
        entries = [_entry(0.05, 0.0015, 0.8, 2.0, 0.67, 1.52, [], []),
                   _entry(0.2, 0.0015, 0.1, 0.2, 0.65, 1.5, [], [])]
        path = _campaign(self.root, "small", entries, (0.5, 0.5), _rows([0.05, 0.2], 0.9, 0.2))
        out = os.path.join(self.root, "out")
        with open(os.devnull, "w", encoding="utf-8") as devnull:
            stdout, reproduction.sys.stdout = reproduction.sys.stdout, devnull
            try:
                self.assertEqual(reproduction.main([path, "--out", out]), 0)
                self.assertEqual(reproduction.main([os.path.join(self.root, "none")]), 2)
            finally:
                reproduction.sys.stdout = stdout
        with open(os.path.join(out, "reproduction.md"), encoding="utf-8") as f:
            table = f.read()
        self.assertIn("| the breakup threshold ε̇_c is nearly flat in thickness | 60 |", table)
        self.assertIn("Rules:", table)
        with self.assertRaisesRegex(StudyError, "tables/points.csv missing"):
            os.remove(os.path.join(path, "tables", "points.csv"))
            reproduction.check([path])


if __name__ == "__main__":
    unittest.main()
