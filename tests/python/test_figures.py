# SPDX-License-Identifier: GPL-3.0-or-later
"""The figures (python/ringfrag/figures.py) of a campaign made in the test: every figure is
written as a valid PNG and PDF, and what it plots is the table's data."""

import io
import math
import os
import shutil
import unittest

import numpy as np

import support

SKIP = support.matplotlib_missing()
if SKIP is None:
    from ringfrag import draw, figures, read_campaign, read_run

LOG_BINS_PER_DECADE = 5


def assert_line_draws_the_fitted_taus(ax, gid, campaign, thickness):
    """The τ line `gid` of `ax` draws exactly the table's fitted τ at that thickness, those at
    their fit's bound left out. Returns the table's points there and the at-bound mask."""
    p = figures._thickness_points(campaign, thickness)
    bound = np.array([figures.point_tau_at_bound(campaign, thickness, r, v)
                      for r, v in zip(p["strain_rate"], p["tau"])], dtype=bool)
    values = np.isfinite(p["tau"]) & ~bound
    line = next(l for l in ax.lines if l.get_gid() == gid)
    drawn = np.isfinite(line.get_ydata())
    np.testing.assert_array_equal(line.get_xdata()[drawn], p["strain_rate"][values])
    np.testing.assert_array_equal(line.get_ydata()[drawn], p["tau"][values])
    return p, bound


def write_synthetic_histograms(campaign, path):
    """tables/histograms.csv of the contract (docs/campaigns.md), from the store's masses."""
    lines = ["thickness,strain_rate,population,bin_lower,bin_upper,count,density,density_se"]
    for t in campaign.plan.thicknesses:
        for r in campaign.plan.strain_rates:
            at = np.nonzero((campaign.runs.thickness == t)
                            & (campaign.runs.strain_rate_normalized == r))[0]
            pools = {"spanning": [], "non_spanning": []}
            for k in at:
                f = campaign.run_fragments(k)
                m = f["mass"] / campaign.runs.mean_cell_mass[k]
                pools["spanning"] += list(m[f["type"] == 0])
                pools["non_spanning"] += list(m[f["type"] != 0])
            for population, masses in pools.items():
                if not masses:
                    continue
                k = np.floor(np.log10(masses) * LOG_BINS_PER_DECADE)
                for b in np.unique(k):
                    lo, hi = 10 ** (b / LOG_BINS_PER_DECADE), 10 ** ((b + 1) / LOG_BINS_PER_DECADE)
                    count = int(np.sum(k == b))
                    density = count / (len(masses) * (hi - lo))
                    lines.append(f"{t},{r},{population},{lo},{hi},{count},{density},"
                                 f"{density / math.sqrt(count)}")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(lines) + "\n")


def write_synthetic_state(run, path, thickness, rate):
    """A kept final state of the contract, from a run's cells and fragments."""
    import h5py  # noqa: PLC0415

    with h5py.File(path, "w") as f:
        f["cells/vertices"] = run.cell_vertices
        f["cells/offsets"] = run.cell_vertex_offset
        f["cells/fragment"] = run.cell_fragment
        f["fragments/type"] = run.fragments.type
        f["fragments/powder"] = run.fragments.powder.astype(np.uint8)
        f.attrs.update(thickness=thickness, strain_rate=rate, seed=1, realization=0)


@unittest.skipIf(SKIP is not None, SKIP)
class CampaignFigures(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        source, cls.sweep = support.campaign()
        # A copy with the histograms and kept states where the campaign has none of its own.
        cls.dir = os.path.join(support.scratch(), "campaign-figures")
        shutil.copytree(source, cls.dir)
        campaign = read_campaign(cls.dir)
        if campaign.histograms is None:
            write_synthetic_histograms(campaign, os.path.join(cls.dir, "tables", "histograms.csv"))
        if not campaign.state_files:
            os.makedirs(os.path.join(cls.dir, "states"))
            run = read_run(support.run_dir())
            for ri in (0, 2):
                write_synthetic_state(run, os.path.join(cls.dir, "states", f"t0_r{ri}.h5"),
                                      support.THICKNESSES[0], support.RATES[ri])
        cls.campaign = read_campaign(cls.dir)

    def points_at(self, thickness, column):
        p = figures._thickness_points(self.campaign, thickness)
        keep = np.isfinite(p[column])
        return p["strain_rate"][keep], p[column][keep]

    def test_the_sweep_drew_its_figures(self):
        source = support.campaign()[0]
        self.assertIn("plots/*.png, *.pdf written", self.sweep.stdout)
        for name in ("phase_diagram", "fractions_vs_rate", "tau_vs_rate", "collapse"):
            for ext in ("png", "pdf"):
                self.assertTrue(os.path.isfile(os.path.join(source, "plots", f"{name}.{ext}")))

    def test_every_figure_is_a_valid_png_and_pdf(self):
        drawn, skipped = draw.draw_all(self.dir, formats=("png", "pdf"), out=io.StringIO())
        # The 2-run points of this campaign may hold fewer spanning pieces than the collapse
        # takes (figures.MIN_SPANNING): that figure is then skipped, saying why.
        self.assertLessEqual(set(skipped), {"spanning_collapse"})
        for why in skipped.values():
            self.assertIn("spanning pieces", why)
        self.assertEqual(set(drawn) | set(skipped), set(figures.CAMPAIGN_FIGURES))
        for name, paths in drawn.items():
            png, pdf = paths
            with open(png, "rb") as f:
                data = f.read()
            self.assertEqual(data[:8], b"\x89PNG\r\n\x1a\n", png)
            self.assertEqual(data[-8:-4], b"IEND", png)
            with open(pdf, "rb") as f:
                data = f.read()
            self.assertEqual(data[:5], b"%PDF-", pdf)
            self.assertIn(b"%%EOF", data[-32:], pdf)
        leftovers = [n for n in os.listdir(os.path.join(self.dir, "plots")) if n.endswith(".tmp")]
        self.assertEqual(leftovers, [])

    def test_fractions_plot_the_table(self):
        fig = figures.draw_fractions_vs_rate(self.campaign)
        for ax, t in zip(fig.axes, support.THICKNESSES):
            line = next(l for l in ax.lines if l.get_gid() == "spanning")
            column = ("number_fraction_spanning" if "number_fraction_spanning" in
                      self.campaign.points else "fraction_spanning")
            x, y = self.points_at(t, column)
            np.testing.assert_array_equal(line.get_xdata(), x)
            np.testing.assert_array_equal(line.get_ydata(), y)
            # The boundaries of characteristic_rates.csv that the grid brackets, as vertical lines.
            rates = figures._boundaries_of(self.campaign, t)
            for name in ("rate_c", "rate_sc", "rate_f", "rate_s"):
                drawn = [l.get_xdata()[0] for l in ax.lines if l.get_gid() == name]
                expected = [rates[name]] if math.isfinite(rates[name]) else []
                self.assertEqual(drawn, expected, name)

    def test_tau_plots_the_table_and_flags_the_fits_at_their_bound(self):
        ax = figures.draw_tau_vs_rate(self.campaign).axes[0]
        for t in support.THICKNESSES:
            label = f"$\\Delta R/R$ = {t:g}"
            p, bound = assert_line_draws_the_fitted_taus(ax, label, self.campaign, t)
            marks = [l for l in ax.lines if str(l.get_gid()).startswith(f"{label} at ")]
            flagged = sorted(x for l in marks for x in l.get_xdata())
            self.assertEqual(flagged, sorted(p["strain_rate"][bound]))
            for l in marks:
                self.assertEqual(l.get_linestyle(), "None")

    def test_totals_and_collapse_plot_the_table(self):
        cases = ((figures.draw_totals_vs_rate, 0, "n_total"),
                 (figures.draw_totals_vs_rate, 1, "mean_mass"), (figures.draw_collapse, 0, "S"))
        for draw_figure, panel, column in cases:
            ax = draw_figure(self.campaign).axes[panel]
            for t in support.THICKNESSES:
                line = next(l for l in ax.lines if l.get_gid() == f"$\\Delta R/R$ = {t:g}")
                x, y = self.points_at(t, column)
                np.testing.assert_array_equal(line.get_xdata(), x, column)
                np.testing.assert_array_equal(line.get_ydata(), y, column)

    def test_phase_diagram_draws_bracketed_rates_and_marks_the_others(self):
        ax = figures.draw_phase_diagram(self.campaign).axes[0]
        entries = self.campaign.summary["per_thickness"]
        for name in ("rate_c", "rate_sc", "rate_f", "rate_s"):
            line = next(l for l in ax.lines if l.get_gid() == name)
            expected = [(e["thickness"], e[name]) for e in entries if e[name] is not None]
            self.assertEqual(list(zip(line.get_xdata(), line.get_ydata())), expected, name)
            for e in entries:
                where = e[name + "_bracket"]["where"]
                marks = [l for l in ax.lines if l.get_gid() == f"{name}_{where}"]
                self.assertEqual(len(marks), 1 if where in ("below", "above") else 0, name)

    def test_mass_distributions_plot_the_histograms(self):
        fig = figures.draw_mass_distributions(self.campaign)
        h = self.campaign.histograms
        for ax, t in zip(fig.axes, support.THICKNESSES):
            for r in support.RATES:
                # Empty bins (density 0) are not drawn on the logarithmic axis.
                rows = ((h["thickness"] == t) & (h["strain_rate"] == r)
                        & (h["population"] == "non_spanning") & (h["density"] > 0))
                lines = [l for l in ax.lines if l.get_gid() == f"hist_{t}_{r}"]
                if not rows.any():
                    self.assertEqual(lines, [])
                    continue
                np.testing.assert_allclose(lines[0].get_xdata(),
                                           np.sqrt(h["bin_lower"][rows] * h["bin_upper"][rows]))
                np.testing.assert_array_equal(lines[0].get_ydata(), h["density"][rows])
            # The τ = 3/2 guide, from the highest density at m ≥ tau_min_mass, where there is one.
            m_min = self.campaign.summary["tau_min_mass"]
            rows = (h["thickness"] == t) & (h["population"] == "non_spanning") & (h["density"] > 0)
            fitted = np.sqrt(h["bin_lower"][rows] * h["bin_upper"][rows]) >= m_min
            self.assertEqual(any(l.get_gid() == "guide" for l in ax.lines), bool(fitted.any()))

    def test_final_states_colour_every_cell_by_its_fragment(self):
        fig = figures.draw_final_states(self.campaign)
        from matplotlib.collections import LineCollection, PolyCollection  # noqa: PLC0415

        collections = [c for ax in fig.axes for c in ax.collections
                       if isinstance(c, PolyCollection)]
        cracks = [c for ax in fig.axes for c in ax.collections if isinstance(c, LineCollection)]
        self.assertEqual(len(collections), len(self.campaign.state_files))
        self.assertEqual(len(cracks), len(self.campaign.state_files))
        for state, collection, crack in zip(self.campaign.kept_states(), collections, cracks):
            category = state.cell_category()
            np.testing.assert_array_equal(collection.categories, category)
            self.assertEqual(len(collection.get_paths()), len(state.cell_fragment))
            # The cracks: every edge between two fragments and the outline, no edge inside one.
            expected = figures.fragment_boundaries(state.cell_polygons(), state.cell_fragment)
            self.assertEqual(len(crack.get_segments()), len(expected))
            self.assertGreater(len(expected), 0)

    def test_fragment_boundaries_are_the_edges_between_fragments(self):
        # Two unit squares side by side: one fragment, the outline only (6 edges); two
        # fragments, the shared edge too (7).
        squares = [np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float),
                   np.array([[1, 0], [2, 0], [2, 1], [1, 1]], float)]
        self.assertEqual(len(figures.fragment_boundaries(squares, np.array([0, 0]))), 6)
        edges = figures.fragment_boundaries(squares, np.array([0, 1]))
        self.assertEqual(len(edges), 7)
        self.assertTrue(any(np.allclose(sorted(map(tuple, e)), [(1, 0), (1, 1)]) for e in edges))

    def test_plot_command_draws_chosen_figures_and_refuses_unknown_ones(self):
        plots = os.path.join(self.dir, "plots")
        shutil.rmtree(plots, ignore_errors=True)
        result = support.ringfrag("plot", self.dir, "tau_vs_rate")
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertEqual(sorted(os.listdir(plots)), ["tau_vs_rate.pdf", "tau_vs_rate.png"])
        result = support.ringfrag("plot", self.dir, "no_such_figure")
        self.assertEqual(result.returncode, 2)
        self.assertIn("unknown figure no_such_figure", result.stderr)

    def test_without_the_interpreter_analyze_keeps_the_tables(self):
        target = os.path.join(support.scratch(), "campaign-no-python")
        shutil.copytree(support.campaign()[0], target)
        shutil.rmtree(os.path.join(target, "plots"))
        os.remove(os.path.join(target, "tables", "points.csv"))
        result = support.ringfrag("analyze", target, env={"RINGFRAG_PYTHON3": "no-such-python3"})
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("figures not drawn: cannot run no-such-python3", result.stderr)
        self.assertTrue(os.path.isfile(os.path.join(target, "tables", "points.csv")))
        self.assertFalse(os.path.exists(os.path.join(target, "plots")))
        result = support.ringfrag("plot", target, env={"RINGFRAG_PYTHON3": "no-such-python3"})
        self.assertEqual(result.returncode, 1)

    def test_a_figure_that_cannot_be_written_leaves_no_file(self):
        target = os.path.join(support.scratch(), "campaign-full-disk")
        shutil.copytree(self.dir, target)
        shutil.rmtree(os.path.join(target, "plots"), ignore_errors=True)
        result = support.ringfrag("plot", target, "tau_vs_rate",
                                  env={"RINGFRAG_FAIL_WRITE": "tau_vs_rate.pdf"})
        self.assertEqual(result.returncode, 1)
        self.assertIn("cannot write", result.stderr)
        self.assertEqual(sorted(os.listdir(os.path.join(target, "plots"))), ["tau_vs_rate.png"])


@unittest.skipIf(SKIP is not None, SKIP)
class DrawErrors(unittest.TestCase):
    def test_an_error_that_names_no_file_names_the_plots_directory(self):
        # Before: "cannot write None: No space left on device" (an OSError from a library).
        import contextlib  # noqa: PLC0415
        import errno  # noqa: PLC0415
        from unittest import mock  # noqa: PLC0415

        from ringfrag import draw  # noqa: PLC0415

        full = OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        stderr = io.StringIO()
        with mock.patch.object(draw, "draw_all", side_effect=full), \
                contextlib.redirect_stderr(stderr):
            status = draw.main(["some/campaign"])
        self.assertEqual(status, 1)
        self.assertIn(f"cannot write {os.path.join('some/campaign', 'plots')}: No space left",
                      stderr.getvalue())
        self.assertNotIn("None", stderr.getvalue())


@unittest.skipIf(SKIP is not None, SKIP)
class ComparisonFigures(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.dir, cls.result = support.comparison()
        from ringfrag import comparison_figures  # noqa: PLC0415

        cls.module = comparison_figures

    def test_compare_drew_the_figures_of_the_tables_it_has(self):
        for name in ("phase_diagram", "tau_vs_rate", "fractions_vs_rate"):
            for ext in ("png", "pdf"):
                self.assertTrue(os.path.isfile(os.path.join(self.dir, "plots", f"{name}.{ext}")),
                                self.result.stderr)

    def test_every_figure_and_its_data(self):
        target = os.path.join(support.scratch(), "comparison-figures")
        shutil.copytree(self.dir, target)
        comparison = self.module.read_comparison(target)
        self.assertEqual(comparison.arms, ["dem", "strong"])
        for arm, campaign in comparison.campaigns.items():
            if campaign.histograms is None:
                write_synthetic_histograms(
                    campaign, os.path.join(target, arm, "tables", "histograms.csv"))
        drawn, skipped = draw.draw_all(target, out=io.StringIO())
        self.assertEqual(skipped, {})
        self.assertEqual(set(drawn), set(self.module.COMPARISON_FIGURES))
        comparison = self.module.read_comparison(target)
        ax = self.module.draw_tau_vs_rate(comparison).axes[0]
        t = comparison.plan.thicknesses[0]
        for arm in comparison.arms:
            campaign = comparison.campaigns[arm]
            assert_line_draws_the_fitted_taus(ax, arm, campaign, t)
        ax = self.module.draw_phase_diagram(comparison).axes[0]
        for arm in comparison.arms:
            table = comparison.campaigns[arm].characteristic_rates
            line = next(l for l in ax.lines if l.get_gid() == f"{arm}_rate_c")
            np.testing.assert_array_equal(line.get_ydata(),
                                          table["rate_c"][np.isfinite(table["rate_c"])])


if __name__ == "__main__":
    unittest.main()
