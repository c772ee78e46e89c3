# SPDX-License-Identifier: GPL-3.0-or-later
"""The reader (python/ringfrag/reader.py) against what the C++ wrote for a run and a campaign
made in the test."""

import json
import os
import shutil
import tempfile
import unittest

import numpy as np

import support
from ringfrag import FRAGMENT_TYPES, read_campaign, read_csv_columns, read_run


class ReadRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir = support.run_dir()
        cls.result = read_run(cls.dir)

    def test_summary_is_summary_json(self):
        with open(os.path.join(self.dir, "summary.json"), encoding="utf-8") as f:
            self.assertEqual(self.result.summary, json.load(f))
        self.assertEqual(self.result.method, "dem")

    def test_fragments_match_the_summary(self):
        fragments, counts = self.result.fragments, self.result.summary["fragments"]
        self.assertEqual(len(fragments), counts["total"])
        for code, name in enumerate(FRAGMENT_TYPES):
            self.assertEqual(int(np.sum(fragments.type == code)), counts[name], name)
            self.assertEqual(int(np.sum(fragments.type_name == name)), counts[name], name)
        self.assertEqual(int(np.sum(fragments.powder)), counts["powder"])
        self.assertEqual(fragments.center_of_mass.shape, (len(fragments), 2))
        self.assertEqual(fragments.velocity.shape, (len(fragments), 2))

    def test_fragments_partition_the_cells(self):
        run = self.result
        self.assertEqual(run.n_cells, run.summary["n_cells"])
        self.assertEqual(int(run.fragments.n_cells.sum()), run.n_cells)
        sizes = np.bincount(run.cell_fragment, minlength=len(run.fragments))
        np.testing.assert_array_equal(sizes, run.fragments.n_cells)

    def test_fragment_masses_sum_to_the_ring_mass(self):
        # Every cell's mass is ρ·area with one density: the fragment masses add up to the ring's
        # mass, and each fragment's mass is ρ × the area of its cells (rounding only: 1e-9).
        run = self.result
        area_of_fragment = np.bincount(run.cell_fragment, weights=run.cell_area,
                                       minlength=len(run.fragments))
        density = run.fragments.mass / area_of_fragment
        np.testing.assert_allclose(density, density[0], rtol=1e-9)
        self.assertAlmostEqual(run.fragments.mass.sum(), density[0] * run.cell_area.sum(),
                               delta=1e-9 * run.fragments.mass.sum())

    def test_cell_polygons_and_time_series(self):
        polygons = self.result.cell_polygons()
        self.assertEqual(len(polygons), self.result.n_cells)
        self.assertTrue(all(p.shape[1] == 2 and len(p) >= 3 for p in polygons))
        series = self.result.time_series
        self.assertIn("time", series)
        self.assertTrue(np.all(np.diff(series["time"]) > 0))
        self.assertEqual(int(series["broken_links"][-1]), self.result.summary["n_links_broken"])

    def test_a_short_repr_text_as_str_and_units(self):
        # The repr used to print every array; text attributes came as bytes; no units.
        text = repr(self.result)
        self.assertLess(len(text), 400, text)
        self.assertIn(f"{self.result.n_cells} cells", text)
        self.assertLess(len(repr(self.result.fragments)), 200)
        self.assertIsInstance(self.result.mesh_attributes["lattice"], str)
        self.assertEqual(self.result.units["final/velocity"], "l0/t")
        self.assertEqual(self.result.units["fragments/mass"], "rho*l0^2")
        self.assertTrue(all(isinstance(u, str) for u in self.result.units.values()))

    def test_a_campaign_is_not_a_run(self):
        with self.assertRaisesRegex(ValueError, "holds a campaign"):
            read_run(support.campaign()[0])
        with self.assertRaises(FileNotFoundError):
            read_run(os.path.join(support.scratch(), "nowhere"))


class ReadCampaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir, _ = support.campaign()
        cls.campaign = read_campaign(cls.dir)

    def test_plan(self):
        plan = self.campaign.plan
        np.testing.assert_array_equal(plan.thicknesses, support.THICKNESSES)
        np.testing.assert_array_equal(plan.strain_rates, support.RATES)
        self.assertEqual(plan.realizations, support.REALIZATIONS)
        self.assertEqual(plan.method, "dem")

    def test_every_run_and_its_fragments(self):
        c = self.campaign
        n = len(support.THICKNESSES) * len(support.RATES) * support.REALIZATIONS
        self.assertEqual(len(c.runs), n)
        self.assertEqual(len(c.run_summaries), n)
        self.assertEqual(c.summary["n_runs_finished"], n)
        for k, run in enumerate(c.runs):
            ti = list(support.THICKNESSES).index(run.thickness)
            ri = list(support.RATES).index(run.strain_rate_normalized)
            self.assertEqual(run.run_id, c.plan.run_id(ti, ri, run.realization))
            fragments = c.run_fragments(k)
            counts = c.run_summaries[k]["fragments"]
            self.assertEqual(len(fragments["mass"]), run.n_fragments)
            self.assertEqual(len(fragments["mass"]), counts["total"])
            self.assertEqual(int(np.sum(fragments["type_name"] == "spanning")), counts["spanning"])
            self.assertEqual(int(np.sum(fragments["powder"])), counts["powder"])

    def test_tables(self):
        c = self.campaign
        points = c.points
        self.assertEqual(len(points["thickness"]), len(support.THICKNESSES) * len(support.RATES))
        np.testing.assert_array_equal(points["realizations"], support.REALIZATIONS)
        np.testing.assert_array_equal(c.characteristic_rates["thickness"], support.THICKNESSES)
        # The table's mean fragment count is the mean over the store's runs of that point.
        for row in range(len(points["thickness"])):
            at = (c.runs.thickness == points["thickness"][row]) & (
                c.runs.strain_rate_normalized == points["strain_rate"][row])
            self.assertAlmostEqual(points["n_total"][row], c.runs.n_fragments[at].mean(), places=8)

    def test_select_by_thickness_and_rate(self):
        c = self.campaign
        self.assertLess(len(repr(c)), 400, repr(c))
        t, r = support.THICKNESSES[0], support.RATES[-1]
        both = c.select(thickness=t, rate=r)
        self.assertEqual(len(both.indices), support.REALIZATIONS)
        self.assertTrue(np.all(both.runs.thickness == t))
        self.assertTrue(np.all(both.runs.strain_rate_normalized == r))
        self.assertEqual(len(both.points["thickness"]), 1)
        for k in both.indices:  # the indices are those of run_fragments
            self.assertEqual(len(c.run_fragments(k)["mass"]), c.runs.n_fragments[k])
        by_thickness = c.select(thickness=t)
        self.assertEqual(len(by_thickness.indices), len(support.RATES) * support.REALIZATIONS)
        self.assertEqual(len(c.select().indices), len(c.runs))
        self.assertEqual(len(c.select(rate=12345.0).indices), 0)

    def test_a_run_is_not_a_campaign(self):
        with self.assertRaisesRegex(ValueError, "holds a run"):
            read_campaign(support.run_dir())
        empty = tempfile.mkdtemp(dir=support.scratch())
        with self.assertRaisesRegex(ValueError, "no campaign"):
            read_campaign(empty)
        without_summary = os.path.join(support.scratch(), "no-summary")
        shutil.copytree(self.dir, without_summary)
        os.remove(os.path.join(without_summary, "summary.json"))
        with self.assertRaisesRegex(FileNotFoundError, "summary.json"):
            read_campaign(without_summary)


class ReadCsv(unittest.TestCase):
    def test_numbers_empty_cells_and_text(self):
        path = os.path.join(support.scratch(), "t.csv")
        with open(path, "w", encoding="utf-8") as f:
            f.write("a,b,c\n1,,x\n2.5,3,y\n")
        t = read_csv_columns(path)
        np.testing.assert_array_equal(t["a"], [1.0, 2.5])
        self.assertTrue(np.isnan(t["b"][0]))
        self.assertEqual(list(t["c"]), ["x", "y"])
        with open(path, "a", encoding="utf-8") as f:
            f.write("1,2\n")
        with self.assertRaisesRegex(ValueError, "line 4"):
            read_csv_columns(path)


if __name__ == "__main__":
    unittest.main()
