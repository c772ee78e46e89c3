# SPDX-License-Identifier: GPL-3.0-or-later
"""ringfrag.screening: a synthetic campaign gives its ratios, cells and verdict counts, a
comparison directory expands into its arms in compare.toml's order, the late-break and
no-powder cells follow the columns of points.csv, and bad directories are refused naming them.
The synthetic campaigns are those of test_reproduction."""

import contextlib
import csv
import io
import json
import os
import shutil
import tempfile
import unittest

from ringfrag import screening
from test_reproduction import _campaign, _entry, _rows


def _good_entries():
    """Two rings and the disc: W = 400 and 20; ε̇_f of the thinnest ring above the grid (5.0);
    α off 2/3 at ΔR/R = 0.2; the disc's τ at the bound of its fit."""
    entries = [
        _entry(0.05, 0.0015, 0.6, None, 0.67, 1.52, [(1.0, 2.0), (2.0, 1.8), (4.0, 1.6)],
               [(0.002, 3.0), (0.01, 3.1), (0.1, 2.9)]),
        _entry(0.2, 0.0015, 0.03, 0.3, 1.2, 1.49, [(0.2, 2.1), (0.5, 1.9), (1.0, 1.7)],
               [(0.002, 3.1), (0.01, 3.2), (0.02, 3.0)]),
        _entry(1.0, 0.0015, None, None, 0.4, 3.999, [(0.1, 2.2), (1.0, 1.9), (4.0, 1.6)], []),
    ]
    entries[0]["rate_f_bracket"] = {"where": "above", "lower": 5.0, "ratio": None}
    return entries


def _finish(path, wall=12.3, runs=36):
    """The parts of a finished campaign that test_reproduction's do not have."""
    with open(os.path.join(path, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    summary.update({"method": "dem", "n_runs_finished": runs, "n_runs_failed": 0})
    with open(os.path.join(path, "summary.json"), "w", encoding="utf-8") as f:
        json.dump(summary, f)
    with open(os.path.join(path, "timing.json"), "w", encoding="utf-8") as f:
        json.dump({"wall_time_s": wall, "runs_this_session": runs}, f)
    return path


def _add_points_columns(path):
    """points.csv with realizations (4), number_fraction_powder (0.05) and late_break_fraction
    (0.3 at rate 0.0016, 0 at the other rates, empty at the top rate 5.0): a mean of 0.1."""
    table = os.path.join(path, "tables", "points.csv")
    with open(table, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        rate = float(r["strain_rate"])
        r.update({"realizations": 4, "number_fraction_powder": 0.05,
                  "late_break_fraction": "" if rate == 5.0 else 0.3 if rate == 0.0016 else 0.0})
    with open(table, "w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def _cells(table, variant):
    """{header: cell} of a variant's row of the Markdown table."""
    lines = table.splitlines()
    headers = [h.strip() for h in lines[0].strip("|").split("|")]
    for line in lines[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        if cells[0] == variant:
            return dict(zip(headers, cells))
    raise AssertionError(f"no row {variant} in\n{table}")


def _main(args):
    """(exit status, stdout, stderr) of screening.main(args)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = screening.main(args)
    return status, out.getvalue(), err.getvalue()


class ScreeningTest(unittest.TestCase):
    def setUp(self):
        self.root = tempfile.mkdtemp(prefix="ringfrag-screening-")
        self.addCleanup(shutil.rmtree, self.root, ignore_errors=True)

    def _good(self, root=None, name="good"):
        return _finish(_campaign(root or self.root, name, _good_entries(), (-0.3, -0.4),
                                 _rows([0.05, 0.2, 1.0], 0.95, 0.01)))

    def test_a_synthetic_campaign_gives_its_ratios_and_verdict_counts(self):
        path = self._good()
        _add_points_columns(path)
        row = screening.screen([path])["variants"][0]
        self.assertEqual(row["name"], "good")
        self.assertEqual(row["thicknesses"], [0.05, 0.2, 1.0])
        self.assertAlmostEqual(row["W"][0]["value"], 400.0)
        self.assertAlmostEqual(row["W"][1]["value"], 20.0)
        self.assertIsNone(row["W"][2])
        self.assertTrue(row["f_over_c"][0]["above_grid"])
        self.assertAlmostEqual(row["f_over_c"][0]["value"], 5.0 / 0.0015)
        self.assertAlmostEqual(row["s_over_c"][2]["value"], 2000.0)
        self.assertAlmostEqual(row["weibull_mu"]["mean"], 3.05)
        self.assertAlmostEqual(row["late_break_fraction"], 0.1)
        self.assertAlmostEqual(row["spanning_above_threshold"][0]["share_without_powder"], 1.0)
        # reproduced: threshold, spanning, ε̇_sc, critical thickness, Weibull, τ, shattering;
        # partly: α; not: ν (negative); undecided: ε̇_f and the crossover (one ring has ε̇_f)
        self.assertEqual(row["verdicts"], {"reproduced": 7, "partly": 1, "not reproduced": 1,
                                           "undecided": 2})
        cells = _cells(screening.markdown({"variants": [row]}), "good")
        self.assertEqual(cells["W = ε̇_sc/ε̇_c"], "400, 20, —")
        self.assertEqual(cells["ε̇_f/ε̇_c"], ">3333, 200, —")
        self.assertEqual(cells["ε̇_s/ε̇_c"], "2000, 2000, 2000")
        self.assertEqual(cells["ε̇_c"], "0.0015, 0.0015, 0.0015")
        self.assertEqual(cells["S at top rate"], "0.01, 0.01, 0.01")
        self.assertEqual(cells["τ planar"], "1.52, 1.49, 4.00*")
        self.assertEqual(cells["α"], "0.67, 1.20, 0.40")
        self.assertEqual(cells["mean μ"], "3.05")
        self.assertEqual(cells["spanning above ε̇_c [%]"], "95, 95, —")
        self.assertEqual(cells["spanning, no powder [%]"], "100, 100, —")
        self.assertEqual(cells["ν collapse"], "-0.300 ± 0.02")
        self.assertEqual(cells["late breaks [%]"], "10")
        self.assertEqual(cells["wall [s]"], "12")
        self.assertEqual(cells["runs"], "36")
        self.assertEqual(cells["claims r/p/n/u"], "7/1/1/2")

    def test_without_the_columns_the_cells_are_empty_and_the_late_column_is_left_out(self):
        row = screening.screen([self._good()])["variants"][0]
        self.assertIsNone(row["late_break_fraction"])
        table = screening.markdown({"variants": [row]})
        self.assertNotIn("late breaks", table)
        self.assertEqual(_cells(table, "good")["spanning, no powder [%]"], "—, —, —")

    def test_a_comparison_expands_into_its_arms_in_compare_toml_order(self):
        comparison = os.path.join(self.root, "comparison")
        os.makedirs(comparison)
        with open(os.path.join(comparison, "compare.toml"), "w", encoding="utf-8") as f:
            f.write('[ring]\nR = 60.0\n\n[compare]\nrate_factor = 1.5\n\n[compare.arms]\n'
                    'strong.method = "dem"\ndem.method = "dem"\n\n'
                    '[compare.arms.strong.set]\n"beam.eps_th" = 0.03\n')
        for arm in ("dem", "strong"):  # made in the other order: the order is compare.toml's
            self._good(comparison, arm)
        single = self._good(name="single")
        result = screening.screen([comparison, single])
        self.assertEqual([r["name"] for r in result["variants"]], ["strong", "dem", "single"])
        self.assertEqual(result["variants"][1]["dir"], os.path.join(comparison, "dem"))
        status, table, _ = _main([comparison])
        self.assertEqual(status, 0)
        self.assertEqual([line.split("|")[1].strip() for line in table.splitlines()[2:4]],
                         ["strong", "dem"])

    def test_main_writes_the_table_and_the_json_and_refuses_a_bad_directory(self):
        path = self._good()
        out = os.path.join(self.root, "out")
        status, table, _ = _main([path, "--out", out])
        self.assertEqual(status, 0)
        with open(os.path.join(out, "screening.md"), encoding="utf-8") as f:
            self.assertEqual(f.read(), table)
        self.assertIn("Key:", table)
        with open(os.path.join(out, "screening.json"), encoding="utf-8") as f:
            self.assertAlmostEqual(json.load(f)["variants"][0]["W"][0]["value"], 400.0)

        missing = os.path.join(self.root, "none")
        status, _, error = _main([path, missing])
        self.assertEqual(status, 2)
        self.assertEqual(len(error.splitlines()), 1)
        self.assertIn(missing, error)

        comparison = os.path.join(self.root, "armless")
        os.makedirs(comparison)
        with open(os.path.join(comparison, "compare.toml"), "w", encoding="utf-8") as f:
            f.write('[compare.arms]\nlost.method = "dem"\n')
        status, _, error = _main([comparison])
        self.assertEqual(status, 2)
        self.assertIn(os.path.join(comparison, "lost"), error)


if __name__ == "__main__":
    unittest.main()
