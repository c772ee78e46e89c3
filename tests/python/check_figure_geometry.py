# SPDX-License-Identifier: GPL-3.0-or-later
"""What a referee sees on the figures, measured with matplotlib's own geometry (CTest
`python_figure_geometry`): every figure of committed campaigns and comparisons
(docs/campaigns/reference: 4 thicknesses × 12 rates; docs/campaigns/r60/dem; the comparisons
docs/compare/uniform_kick/dem-fem, three arms of which two are FEM arms, and docs/compare/dem-fem,
seven arms) and of a small campaign made here (its kept final states) is drawn, the canvas
drawn, and then

* no legend (of an axes or of the figure) covers a data point of any line or collection of the
  figure: the legend's get_window_extent() against the display coordinates of every vertex;
* no two series of one axes share colour and marker (nor, for lines without markers, colour and
  line style), so that every series can be told from the others;
* no axes on show is empty;
* a τ fit at its bound is never drawn as a value: no joined line or filled marker of the τ
  figures passes through it (an open marker or an arrow may flag it), and no fitted curve of it
  is drawn in mass_distributions.

Not named test_*.py, so that python_ringfrag's discovery does not run it a second time."""

import os
import unittest

import numpy as np

import support

SKIP = support.matplotlib_missing()
if SKIP is None:
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.collections import LineCollection, PathCollection, PolyCollection
    from matplotlib.colors import to_rgba

    from ringfrag import comparison_figures, figures, read_campaign
    from ringfrag.finite_size import tau_at_bound

SOURCE = os.environ.get("RINGFRAG_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CAMPAIGNS = ("docs/campaigns/reference", "docs/campaigns/r60/dem")
COMPARISONS = ("docs/compare/uniform_kick/dem-fem", "docs/compare/dem-fem")
NO_MARKER = (None, "", " ", "None", "none")


def _finite(points):
    points = np.asarray(points, float).reshape(-1, 2)
    return points[np.all(np.isfinite(points), axis=1)]


def data_points(ax):
    """Display coordinates of every vertex of the axes' lines and collections that lies inside
    the axes (a point clipped away is not on show). Background shading (gid 'regime…') is no
    data."""
    parts = []
    for line in ax.lines:
        if line.get_visible():
            parts.append(line.get_transform().transform(_finite(line.get_xydata())))
    for collection in ax.collections:
        if not collection.get_visible() or str(collection.get_gid() or "").startswith("regime"):
            continue
        if isinstance(collection, PathCollection):
            offsets = _finite(collection.get_offsets())
            parts.append(collection.get_offset_transform().transform(offsets))
        elif isinstance(collection, LineCollection):
            for segment in collection.get_segments():
                parts.append(collection.get_transform().transform(_finite(segment)))
        elif isinstance(collection, PolyCollection):
            for path in collection.get_paths():
                parts.append(collection.get_transform().transform(_finite(path.vertices)))
    if not parts:
        return np.zeros((0, 2))
    points = np.concatenate([p for p in parts if len(p)] or [np.zeros((0, 2))])
    box = ax.get_window_extent()
    inside = ((points[:, 0] >= box.x0 - 0.5) & (points[:, 0] <= box.x1 + 0.5)
              & (points[:, 1] >= box.y0 - 0.5) & (points[:, 1] <= box.y1 + 0.5))
    return points[inside]


def legends(fig):
    found = list(fig.legends)
    for ax in fig.axes:
        found += [a for a in ax.get_children() if isinstance(a, matplotlib.legend.Legend)]
    return [leg for leg in found if leg.get_visible()]


def _caplines(ax):
    caps = set()
    for container in ax.containers:
        if isinstance(container, matplotlib.container.ErrorbarContainer):
            _, caplines, _ = container.lines
            caps.update(id(c) for c in caplines)
    return caps


def _color(c):
    return "none" if isinstance(c, str) and c.lower() == "none" else tuple(np.round(to_rgba(c), 3))


def series_keys(ax):
    """(key, gid) of every series of the axes: a line with points, not an error bar's cap."""
    caps = _caplines(ax)
    keys = []
    for line in ax.lines:
        if id(line) in caps or not line.get_visible() or len(_finite(line.get_xydata())) == 0:
            continue
        marker = line.get_marker()
        if marker in NO_MARKER:
            if line.get_linestyle() in NO_MARKER:
                continue
            # get_linestyle() names every dash pattern "--": the pattern itself tells them apart.
            dashes = getattr(line, "_unscaled_dash_pattern", None) or line.get_linestyle()
            key = ("line", _color(line.get_color()), str(dashes))
        else:
            key = ("marker", _color(line.get_color()), str(marker),
                   _color(line.get_markerfacecolor()), line.get_fillstyle())
        keys.append((key, line.get_gid() or line.get_label()))
    return keys


def filled_or_joined(line):
    """Whether a line draws its points as values: joined, or with filled markers (an open marker
    or an arrow, a mathtext marker such as $\\uparrow$, flags a point instead)."""
    joined = line.get_linestyle() not in NO_MARKER
    face = line.get_markerfacecolor()
    marker = line.get_marker()
    filled = marker not in NO_MARKER and not (isinstance(marker, str) and marker.startswith("$")) \
        and not (isinstance(face, str) and face.lower() == "none")
    return joined or filled


def bound_taus(campaign):
    """[(thickness, rate, τ)] of the grid points whose τ fit ran to its bound."""
    out = []
    for entry in campaign.summary.get("per_thickness", []):
        for p in entry.get("points", []):
            tau = p.get("tau")
            if tau is None:
                continue
            at = p["tau_at_bound"] if "tau_at_bound" in p else tau_at_bound(tau)
            if at:
                out.append((entry["thickness"], p["strain_rate"], tau))
    return out


class Checks:
    """The checks, over a dict {label: Figure}."""

    def check_figure(self, label, fig):
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        points = [data_points(ax) for ax in fig.axes if ax.get_visible()]
        points = np.concatenate(points) if points else np.zeros((0, 2))
        for leg in legends(fig):
            box = leg.get_window_extent(renderer)
            covered = ((points[:, 0] > box.x0) & (points[:, 0] < box.x1)
                       & (points[:, 1] > box.y0) & (points[:, 1] < box.y1))
            self.assertFalse(covered.any(),
                             f"{label}: a legend covers {int(covered.sum())} data point(s)")
        for ax in fig.axes:
            if not ax.get_visible() or not ax.axison:
                continue
            self.assertGreater(len(data_points(ax)), 0,
                               f"{label}: an empty panel ({ax.get_title()!r})")
            seen = {}
            for key, gid in series_keys(ax):
                self.assertNotIn(key, seen, f"{label} ({ax.get_title()!r}): series {gid!r} and "
                                 f"{seen.get(key)!r} share colour and marker {key}")
                seen[key] = gid

    def check_no_bound_value(self, label, fig, campaigns):
        bound = [b for c in campaigns for b in bound_taus(c)]
        for ax in fig.axes:
            for line in ax.lines:
                if not filled_or_joined(line):
                    continue
                xy = _finite(line.get_xydata())
                for _, rate, tau in bound:
                    hit = np.isclose(xy[:, 0], rate, rtol=1e-9) & np.isclose(xy[:, 1], tau,
                                                                              rtol=1e-12)
                    self.assertFalse(hit.any(), f"{label}: τ = {tau:g} at its bound, rate "
                                     f"{rate:g}, drawn as a value ({line.get_gid()!r})")


@unittest.skipIf(SKIP is not None, SKIP)
class CampaignFigureGeometry(unittest.TestCase, Checks):
    def test_committed_campaigns(self):
        for path in CAMPAIGNS:
            campaign = read_campaign(os.path.join(SOURCE, path))
            drawn = 0
            for name, draw in figures.CAMPAIGN_FIGURES.items():
                with self.subTest(campaign=path, figure=name):
                    try:
                        fig = draw(campaign)
                    except figures.MissingData:
                        continue
                    drawn += 1
                    self.check_figure(f"{path} {name}", fig)
                    if name == "tau_vs_rate":
                        self.check_no_bound_value(f"{path} {name}", fig, [campaign])
                    if name == "mass_distributions":
                        gids = {line.get_gid() for ax in fig.axes for line in ax.lines}
                        for t, rate, tau in bound_taus(campaign):
                            self.assertNotIn(f"tau_{t}_{rate}", gids,
                                             f"{path}: the fit τ = {tau:g} at its bound drawn")
                    matplotlib.pyplot.close(fig)
            self.assertGreaterEqual(drawn, 7, path)

    def test_a_campaign_with_kept_states(self):
        source, _ = support.campaign()
        campaign = read_campaign(source)
        drawn = []
        for name, draw in figures.CAMPAIGN_FIGURES.items():
            with self.subTest(figure=name):
                try:
                    fig = draw(campaign)
                except figures.MissingData:
                    continue
                drawn.append(name)
                self.check_figure(f"small campaign {name}", fig)
                matplotlib.pyplot.close(fig)
        if campaign.state_files:
            self.assertIn("final_states", drawn)


@unittest.skipIf(SKIP is not None, SKIP)
class ComparisonFigureGeometry(unittest.TestCase, Checks):
    def test_committed_comparisons(self):
        for path in COMPARISONS:
            comparison = comparison_figures.read_comparison(os.path.join(SOURCE, path))
            for name, draw in comparison_figures.COMPARISON_FIGURES.items():
                with self.subTest(comparison=path, figure=name):
                    fig = draw(comparison)
                    self.check_figure(f"{path} {name}", fig)
                    if name == "tau_vs_rate":
                        self.check_no_bound_value(f"{path} {name}", fig,
                                                  list(comparison.campaigns.values()))
                    matplotlib.pyplot.close(fig)


if __name__ == "__main__":
    unittest.main()
