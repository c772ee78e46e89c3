# SPDX-License-Identifier: GPL-3.0-or-later
"""The in-process module (ringfrag.inprocess over ringfrag._native): the same results as the
command line, bit for bit, for a mesh, a DEM run, a FEM run and a campaign; the same files when
asked; configuration from dicts; errors naming the key; Ctrl-C; the DataFrames."""

import importlib
import os
import signal
import subprocess
import sys
import tempfile
import textwrap
import unittest

import numpy as np

import support

import ringfrag
from ringfrag import inprocess


def _missing(module):
    """None when `module` imports, else why not."""
    try:
        importlib.import_module(module)
        return None
    except ImportError as error:
        return str(error)


NATIVE = _missing("ringfrag._native")  # built with -DRINGFRAG_PYTHON_MODULE=OFF: skipped
PANDAS = _missing("pandas")

#: The run of support.run_dir(), as a dict.
RUN = {"ring": {"R": 10}, "load": {"strain_rate": 0.05}}


def _without_performance(summary):
    # The machine-dependent figures (docs/output.md: wall time, the throughputs) and the
    # provenance's date and commit differ from one process to the next; nothing else may.
    return {k: v for k, v in summary.items()
            if k not in ("provenance", "wall_time_s") and not k.endswith("_per_s")}


@unittest.skipIf(NATIVE, f"ringfrag._native not built: {NATIVE}")
class InProcessRun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        os.environ.setdefault("RINGFRAG_CACHE_DIR", os.path.join(support.scratch(), "cache"))
        cls.cli = ringfrag.read_run(support.run_dir())
        cls.result = ringfrag.run(RUN, progress=False)

    def test_the_same_run_as_the_command_bit_for_bit(self):
        a, b = self.result, self.cli
        self.assertIsNone(a.dir)
        np.testing.assert_array_equal(a.fragments.mass, b.fragments.mass)
        np.testing.assert_array_equal(a.fragments.type, b.fragments.type)
        np.testing.assert_array_equal(a.fragments.center_of_mass, b.fragments.center_of_mass)
        np.testing.assert_array_equal(a.cell_fragment, b.cell_fragment)
        np.testing.assert_array_equal(a.cell_vertices, b.cell_vertices.reshape(-1, 2))
        np.testing.assert_array_equal(a.final["position"], b.final["position"].reshape(-1, 2))
        np.testing.assert_array_equal(a.final["link_intact"], b.final["link_intact"])
        self.assertEqual(sorted(a.time_series), sorted(b.time_series))
        for name in a.time_series:
            np.testing.assert_array_equal(a.time_series[name], b.time_series[name], name)
        self.assertEqual(_without_performance(a.summary), _without_performance(b.summary))
        self.assertEqual(a.summary["provenance"]["version"], b.summary["provenance"]["version"])
        self.assertEqual(a.mesh_attributes, b.mesh_attributes)

    def test_the_same_files_when_asked(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "run")
            written = ringfrag.run(RUN, out=out, progress=False)
            self.assertEqual(written.dir, out)
            self.assertEqual(sorted(os.listdir(out)), sorted(os.listdir(self.cli.dir)))
            again = ringfrag.read_run(out)
            np.testing.assert_array_equal(again.fragments.mass, written.fragments.mass)
            self.assertEqual(again.units, written.units)
            self.assertEqual(written.units["final/velocity"], "l0/t")
            # A second job into the same directory is the command's: it replaces the run.
            ringfrag.run(RUN, out=out, progress=False)

    def test_a_dict_dotted_keys_and_set_are_one_configuration(self):
        nested = inprocess.resolve_config(RUN)
        self.assertEqual(nested, inprocess.resolve_config({"ring.R": 10, "load.strain_rate": 0.05}))
        self.assertEqual(nested, inprocess.resolve_config(set=["ring.R=10", "load.strain_rate=0.05"]))
        self.assertIn("R = 10", nested)
        self.assertEqual(self.result.config_toml.count("[ring]"), 1)

    def test_a_bad_key_names_the_key(self):
        with self.assertRaises(ValueError) as caught:
            ringfrag.run({"ring": {"raduis": 10}})
        self.assertIsInstance(caught.exception, inprocess.ConfigError)
        self.assertIn("ring.raduis", str(caught.exception))
        self.assertIn("ring.R", str(caught.exception))  # the suggestion
        with self.assertRaises(inprocess.ConfigError) as caught:
            ringfrag.run({"load": {"strain_rate": -1.0}})
        self.assertIn("load.strain_rate", str(caught.exception))
        with self.assertRaises(ValueError):
            ringfrag.run(method="dme")

    def test_mesh(self):
        mesh = ringfrag.mesh({"ring": {"R": 10}})
        self.assertEqual(mesh.n_cells, self.result.n_cells)
        np.testing.assert_array_equal(mesh.cell_area, self.result.cell_area)
        self.assertEqual(mesh.links.shape, (self.result.summary["n_links"], 2))
        self.assertTrue(np.all(mesh.links[:, 0] < mesh.links[:, 1]))
        with tempfile.TemporaryDirectory() as tmp:
            ringfrag.mesh({"ring": {"R": 10}}, out=os.path.join(tmp, "mesh"))
            self.assertIn("mesh.h5", os.listdir(os.path.join(tmp, "mesh")))

    @unittest.skipIf(PANDAS, f"pandas missing: {PANDAS}")
    def test_run_frames(self):
        fragments = self.result.frame("fragments")
        self.assertEqual(len(fragments), len(self.result.fragments))
        self.assertAlmostEqual(fragments["mass"].sum(), self.result.fragments.mass.sum())
        series = self.result.frame("time_series")
        self.assertIn("kinetic", series.columns)
        cells = self.result.frame("cells")
        self.assertEqual(len(cells), self.result.n_cells)

    def test_fem_in_process_is_the_command_s(self):
        if "fem" not in ringfrag.methods():
            self.skipTest("a build without the FEM")
        args = {"ring": {"R": 10}, "load": {"strain_rate": 0.05}, "run": {"t_max": 2.0}}
        result = ringfrag.run(args, method="fem", progress=False)
        cli = support.ringfrag("fem", "--set", "ring.R=10", "--set", "load.strain_rate=0.05",
                               "--set", "run.t_max=2.0", "--out",
                               os.path.join(support.scratch(), "fem-cli"))
        self.assertEqual(cli.returncode, 0, cli.stderr)
        b = ringfrag.read_run(os.path.join(support.scratch(), "fem-cli"))
        np.testing.assert_array_equal(result.fragments.mass, b.fragments.mass)
        np.testing.assert_array_equal(result.cell_fragment, b.cell_fragment)
        self.assertEqual(result.summary["n_steps"], b.summary["n_steps"])


@unittest.skipIf(NATIVE, f"ringfrag._native not built: {NATIVE}")
class InProcessCampaign(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cli_dir = support.campaign()[0]
        cls.tmp = tempfile.mkdtemp(dir=support.scratch())
        config = {
            "ring": {"R": 8},
            "sweep": {"thicknesses": support.THICKNESSES, "strain_rates": support.RATES,
                      "realizations": support.REALIZATIONS, "workers": 1},
        }
        if support._knows("keep_states"):
            config["sweep"]["keep_states"] = [support.RATES[0], support.RATES[-1]]
        cls.campaign = ringfrag.sweep(config, out=os.path.join(cls.tmp, "campaign"), progress=False)
        cls.cli = ringfrag.read_campaign(cls.cli_dir)

    def test_the_same_tables_as_the_command(self):
        for table in ("points.csv", "characteristic_rates.csv"):
            with open(os.path.join(self.cli_dir, "tables", table), encoding="utf-8") as f:
                expected = f.read()
            with open(os.path.join(self.campaign.dir, "tables", table), encoding="utf-8") as f:
                self.assertEqual(f.read(), expected, table)
        self.assertEqual(len(self.campaign.runs), len(self.cli.runs))
        np.testing.assert_array_equal(self.campaign.fragments["mass"], self.cli.fragments["mass"])

    def test_analyze_again(self):
        again = ringfrag.analyze(self.campaign.dir)
        self.assertEqual(again.summary["n_runs_finished"], len(self.cli.runs))

    @unittest.skipIf(PANDAS, f"pandas missing: {PANDAS}")
    def test_campaign_frames_name_the_rate_once(self):
        points = self.campaign.frame("points")
        self.assertIn("strain_rate_normalized", points.columns)
        self.assertNotIn("strain_rate", points.columns)
        runs = self.campaign.frame("runs")
        self.assertEqual(len(runs), len(self.campaign.runs))
        self.assertIn("strain_rate_normalized", runs.columns)
        fragments = self.campaign.frame("fragments")
        self.assertEqual(len(fragments), len(self.campaign.fragments["mass"]))
        # Each fragment's run: the counts per run are the runs' fragment counts.
        np.testing.assert_array_equal(fragments.groupby("run").size().to_numpy(),
                                      np.asarray(self.campaign.runs["n_fragments"]))
        per_point = fragments.merge(runs, left_on="run", right_index=True)
        self.assertEqual(per_point["strain_rate_normalized"].nunique(), len(support.RATES))
        with self.assertRaises(ValueError):
            self.campaign.frame("nothing")


@unittest.skipIf(NATIVE, f"ringfrag._native not built: {NATIVE}")
class InProcessInterruption(unittest.TestCase):
    def test_ctrl_c_stops_the_run_and_the_next_job_runs(self):
        # A ring that runs for many seconds, interrupted after one: KeyboardInterrupt within a
        # step, then a second job in the same interpreter runs to its end.
        script = textwrap.dedent("""
            import os, signal, threading, time, ringfrag
            threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
            start = time.monotonic()
            try:
                ringfrag.run({"ring.R": 60, "run.t_max": 1000.0, "run.t_min": 1000.0}, progress=False)
                print("finished")
            except KeyboardInterrupt as e:
                print("interrupted after", round(time.monotonic() - start, 1), "s:", e)
            r = ringfrag.run({"ring.R": 10, "run.t_max": 1.0}, progress=False)
            print("next job:", r.summary["end_reason"])
        """)
        result = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                                timeout=300, env=dict(os.environ, OMP_NUM_THREADS="1"))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("interrupted after", result.stdout)
        self.assertIn("interrupted", result.stdout.split("s:", 1)[1])
        self.assertIn("next job: t_max", result.stdout)
        # Python's own handler is back after the job: a SIGINT now is a KeyboardInterrupt.
        self.assertIs(signal.getsignal(signal.SIGINT), signal.default_int_handler)


if __name__ == "__main__":
    unittest.main()
