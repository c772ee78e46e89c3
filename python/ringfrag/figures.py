# SPDX-License-Identifier: GPL-3.0-or-later
"""The figures of a campaign (``ringfrag analyze``); those of a comparison are in
:mod:`ringfrag.comparison_figures`, and :mod:`ringfrag.draw` draws either into DIR/plots/
(``python3 -m ringfrag.draw DIR [FIGURE ...] [--format png,pdf]``).

Every figure is drawn from the tables and summary.json that ``ringfrag analyze`` wrote: nothing
is fitted here, the fitted lines are drawn from the fitted numbers. Each ``draw_*`` function
takes a :class:`ringfrag.reader.Campaign` and returns the matplotlib Figure, or raises
:class:`MissingData` when the directory does not hold its data (kept states, histograms), so
that a test can inspect what was plotted.
"""

import math
import os

import numpy as np

from ringfrag.fit_rules import MIN_SPANNING, tau_at_bound

STYLE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ringfrag.mplstyle")
SINGLE_COLUMN = 3.4  #: in, a journal's column
DOUBLE_COLUMN = 7.0  #: in, the full text width

RATE_LABEL = r"$\dot\varepsilon R/v_e$"
THICKNESS_LABEL = r"$\Delta R/R$"
MASS_LABEL = r"$m/\bar m_\mathrm{cell}$"
#: What histograms.csv's density is: fragments per run per unit of m/m̄_cell (not a probability).
DENSITY_LABEL = "fragments per run per unit mass,\n" + r"$n(m)$ [$1/\bar m_\mathrm{cell}$]"
SPANNING_DENSITY_LABEL = ("spanning pieces per run per unit\n"
                          + r"mass, $n_s(m_s)$ [$1/\bar m_\mathrm{cell}$]")
#: The markers that, with a sequential colour, tell the rates (or arms) apart.
MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "h")
#: A τ fit at the upper and at the lower bound of its search (arrows: not values).
BOUND_MARKERS = (r"$\uparrow$", r"$\downarrow$")
#: Shift of successive series along x, in points, so that equal values do not hide each other
#: (a display offset: the plotted data stay the tables').
DODGE_POINTS = 1.8

#: The four characteristic rates: column, symbol, line style.
BOUNDARIES = (
    ("rate_c", r"$\dot\varepsilon_c$", (0, (1, 1))),
    ("rate_sc", r"$\dot\varepsilon_{sc}$", (0, (4, 2))),
    ("rate_f", r"$\dot\varepsilon_f$", (0, (4, 1, 1, 1))),
    ("rate_s", r"$\dot\varepsilon_s$", "-"),
)
#: The regimes between the boundaries, from slow to fast.
REGIMES = ("intact", "segmentation", "crossover", "planar", "shattering")

#: Colours of the fragment types and of powder (shared by every figure and the final states).
TYPE_COLORS = {
    "spanning": "#0072B2",
    "bulk": "#009E73",
    "inner_surface": "#E69F00",
    "outer_surface": "#D55E00",
    "powder": "#555555",
}
TYPE_LABELS = {
    "spanning": "spanning",
    "bulk": "bulk",
    "inner_surface": "inner surface",
    "outer_surface": "outer surface",
    "powder": "powder",
}
#: The spellings a table may use for a type in its column names.
TYPE_COLUMN_NAMES = {
    "spanning": ("spanning",),
    "bulk": ("bulk",),
    "inner_surface": ("inner", "inner_surface"),
    "outer_surface": ("outer", "outer_surface"),
    "powder": ("powder",),
}
CATEGORIES = ("spanning", "bulk", "inner_surface", "outer_surface", "powder")


class MissingData(Exception):
    """The directory does not hold what a figure needs (the message says what)."""


def _plt():
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    plt.style.use(STYLE)
    return plt


# --- helpers ------------------------------------------------------------------------------------


def _format_number(v):
    return f"{v:g}"


def _grid(plt, n, width=DOUBLE_COLUMN, height_per_row=2.1):
    """n panels, two per row (one for n = 1, in a single column)."""
    if n <= 1:
        fig, ax = plt.subplots(figsize=(SINGLE_COLUMN, 2.6), squeeze=False)
    else:
        rows = (n + 1) // 2
        fig, ax = plt.subplots(rows, 2, figsize=(width, height_per_row * rows), squeeze=False)
    axes = list(ax.ravel())
    for extra in axes[n:]:
        extra.set_visible(False)
    return fig, axes[:n]


def _column(table, base, suffix=""):
    """The first column of `table` named base with one of the spellings, or None."""
    for name in base:
        if name + suffix in table:
            return table[name + suffix]
    return None


def _type_column(points, prefix, category, suffix=""):
    return _column(points, [prefix + n for n in TYPE_COLUMN_NAMES[category]], suffix)


def _errorbar(ax, x, y, err, **kwargs):
    """ax.errorbar of the finite points only; its data line gets the label as gid (for tests)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    keep = np.isfinite(x) & np.isfinite(y)
    if ax.get_yscale() == "log":
        keep &= y > 0
    e = None
    if err is not None:
        e = np.nan_to_num(np.asarray(err, float)[keep], nan=0.0)
    kwargs.setdefault("marker", "o")
    container = ax.errorbar(x[keep], y[keep], yerr=e, **kwargs)
    line = container.lines[0]
    if line.get_gid() is None:
        line.set_gid(kwargs.get("label"))  # the legend's label sits on the container
    return line


def _boundaries_of(campaign, thickness):
    """{column: rate or NaN} of characteristic_rates.csv at that thickness."""
    table = campaign.characteristic_rates
    rows = np.nonzero(np.isclose(table["thickness"], thickness, rtol=1e-9, atol=0))[0]
    if len(rows) == 0:
        return {}
    return {name: float(table[name][rows[0]]) for name, _, _ in BOUNDARIES if name in table}


def _draw_boundaries(ax, campaign, thickness):
    """The four characteristic rates as vertical lines (those bracketed by the grid)."""
    for name, symbol, style in BOUNDARIES:
        rate = _boundaries_of(campaign, thickness).get(name, math.nan)
        if math.isfinite(rate):
            ax.axvline(rate, color="0.45", linestyle=style, linewidth=0.7, label=symbol, gid=name)


def _thickness_points(campaign, thickness):
    rows = campaign.point_rows(thickness)
    order = np.argsort(campaign.points["strain_rate"][rows])
    return {k: v[rows][order] for k, v in campaign.points.items()}


def _per_thickness(campaign):
    return [float(t) for t in campaign.plan.thicknesses]


def _thickness_summary(campaign, thickness):
    for entry in campaign.summary.get("per_thickness", []):
        if math.isclose(entry["thickness"], thickness, rel_tol=1e-9):
            return entry
    return {}


def _value(v):
    """A number of summary.json (null → NaN)."""
    return math.nan if v is None else float(v)


def _legend(ax, **kwargs):
    """A legend when the axes have labelled artists (no warning for an empty panel)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kwargs)


def _figure_legend(fig, axes=None, handles=None, ncol=4, title=None):
    """One legend for the whole figure, below its panels, so that it covers no data: the
    labelled artists of `axes` (all of the figure's), each label once, or `handles`. Call after
    tight_layout (savefig's bbox "tight" keeps it)."""
    if handles is None:
        found = {}
        for ax in axes if axes is not None else fig.axes:
            for handle, label in zip(*ax.get_legend_handles_labels()):
                found.setdefault(label, handle)
        handles = [(h, label) for label, h in found.items()]
    else:
        handles = [(h, h.get_label()) for h in handles]
    if not handles:
        return None
    return fig.legend([h for h, _ in handles], [label for _, label in handles],
                      loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=min(ncol, len(handles)),
                      title=title, borderaxespad=0.2)


def rate_styles(rates):
    """{rate: {"color", "marker"}}: a sequential map (dark to light with the rate, viridis) and a
    marker cycle, so that neighbouring rates differ in both and no two rates share both."""
    from matplotlib import colormaps  # noqa: PLC0415

    cmap = colormaps["viridis"]
    rates = sorted(float(r) for r in rates)
    n = max(len(rates) - 1, 1)
    return {r: {"color": cmap(0.9 * k / n), "marker": MARKERS[k % len(MARKERS)]}
            for k, r in enumerate(rates)}


def dodge(fig, artists, index, count, points=DODGE_POINTS):
    """Shifts the artists (a series' line, caps and bars) by (index − (count − 1)/2) × `points`
    along x on the display, so that series with equal values stay visible."""
    from matplotlib.container import Container  # noqa: PLC0415
    from matplotlib.transforms import ScaledTranslation  # noqa: PLC0415

    dx = (index - (count - 1) / 2.0) * points / 72.0
    if dx == 0:
        return
    offset = ScaledTranslation(dx, 0, fig.dpi_scale_trans)
    flat = []
    for a in artists if isinstance(artists, (list, tuple, Container)) else [artists]:
        if isinstance(a, (list, tuple, Container)):
            flat.extend(a)
        elif a is not None:
            flat.append(a)
    for a in flat:
        a.set_transform(a.get_transform() + offset)


def point_tau_at_bound(campaign, thickness, rate, tau):
    """Whether the τ fit of a grid point ran to its bound: summary.json's `tau_at_bound` of the
    point where it is written, else the value against the search interval."""
    point = _point_summary(_thickness_summary(campaign, thickness), rate)
    if "tau_at_bound" in point:
        return bool(point["tau_at_bound"])
    return math.isfinite(tau) and tau_at_bound(tau)


def tau_series(ax, campaign, thickness, color, marker, label, fig=None, index=0, count=1,
               dodge_points=DODGE_POINTS):
    """τ against the rate at one thickness: the fitted values with their errors, joined only
    between neighbouring values (a missing fit or one at its bound breaks the line); a fit at
    its bound is an arrow at the bound pointing past it (up at τ → 4, down at τ → 0), never
    joined. Returns the values' line (gid = label)."""
    p = _thickness_points(campaign, thickness)
    x = np.asarray(p["strain_rate"], float)
    tau = np.asarray(p["tau"], float)
    err = p.get("tau_se")
    bound = np.array([point_tau_at_bound(campaign, thickness, r, v) for r, v in zip(x, tau)],
                     dtype=bool)
    values = np.where(bound, np.nan, tau)
    e = None if err is None else np.where(bound | ~np.isfinite(values), np.nan, err)
    # The first and last finite values delimit the line; NaN inside it breaks it.
    finite = np.nonzero(np.isfinite(values))[0]
    keep = slice(finite[0], finite[-1] + 1) if len(finite) else slice(0, 0)
    container = ax.errorbar(x[keep], values[keep],
                            yerr=None if e is None else np.nan_to_num(e[keep], nan=0.0),
                            color=color, marker=marker, label=label)
    line = container.lines[0]
    line.set_gid(label)
    if fig is not None:
        dodge(fig, [container.lines[0], container.lines[1], container.lines[2]], index, count,
              dodge_points)
    for where, mark in (("upper", BOUND_MARKERS[0]), ("lower", BOUND_MARKERS[1])):
        at = bound & ((tau > 2.0) if where == "upper" else (tau <= 2.0))
        if at.any():
            mark_line, = ax.plot(x[at], tau[at], marker=mark, markersize=5, color=color,
                                 linestyle="none", label="_at_bound",
                                 gid=f"{label} at {where} bound")
            if fig is not None:
                dodge(fig, [mark_line], index, count, dodge_points)
    return line


def at_bound_handle():
    """The legend entry of tau_series' arrows."""
    from matplotlib.lines import Line2D  # noqa: PLC0415

    return Line2D([], [], marker=BOUND_MARKERS[0], markersize=5, color="0.3", linestyle="none",
                  label=r"$\tau$ fit at its bound (0 or 4): no value")


def _rate_axis(ax):
    ax.set_xscale("log")
    ax.set_xlabel(RATE_LABEL)


def _histogram(campaign, thickness, rate, population):
    """(centres, density, density_se) of tables/histograms.csv at a grid point, bins with mass."""
    h = campaign.histograms
    if h is None:
        raise MissingData("needs tables/histograms.csv (written by ringfrag analyze)")
    rows = (
        np.isclose(h["thickness"], thickness, rtol=1e-9, atol=0)
        & np.isclose(h["strain_rate"], rate, rtol=1e-9, atol=0)
        & (h["population"] == population)
        & (h["density"] > 0)
    )
    centres = np.sqrt(h["bin_lower"][rows] * h["bin_upper"][rows])
    return centres, h["density"][rows], h["density_se"][rows]


def _pieces_per_run(campaign, thickness, rate, population):
    """The integral of a histogram of tables/histograms.csv: its density is count / (runs × bin
    width), so Σ density × width is the mean number of pieces of `population` per run — the
    factor that puts a fitted probability density on the histogram's scale."""
    h = campaign.histograms
    rows = (
        np.isclose(h["thickness"], thickness, rtol=1e-9, atol=0)
        & np.isclose(h["strain_rate"], rate, rtol=1e-9, atol=0)
        & (h["population"] == population)
    )
    return float(np.sum(h["density"][rows] * (h["bin_upper"][rows] - h["bin_lower"][rows])))


# --- the campaign's figures ---------------------------------------------------------------------


def fragment_boundaries(polygons, cell_fragment):
    """The cracks of a final state: every edge of a cell that no cell of the same fragment
    shares — an edge between two fragments, or one on the ring's (or a hole's) outline — as
    (k, 2, 2) segments. Edges are matched by their end points rounded to 1e-6 l0."""
    owners = {}
    for c, poly in enumerate(polygons):
        n = len(poly)
        for i in range(n):
            a, b = poly[i], poly[(i + 1) % n]
            key = tuple(sorted((tuple(np.round(a, 6)), tuple(np.round(b, 6)))))
            owners.setdefault(key, []).append(c)
    segments = []
    for key, cells in owners.items():
        if len(cells) == 1 or len({int(cell_fragment[c]) for c in cells}) > 1:
            segments.append(key)
    return np.array(segments, float).reshape(-1, 2, 2)


def _fragment_shade(color, k):
    """Fragment k's shade of its type's colour, ±18 % in lightness, neighbours in id apart (the
    golden-ratio sequence, as fragments.png), so that two touching fragments differ."""
    from matplotlib.colors import to_rgb  # noqa: PLC0415

    u = math.fmod(0.6180339887498949 * k, 1.0)
    f = 0.82 + 0.36 * u
    return tuple(c * f if f <= 1 else c + (1 - c) * (f - 1) for c in to_rgb(color))


def draw_final_states(campaign):
    """The kept final states: fragments at their original positions coloured by type (each
    fragment its own shade), the cracks — the edges between fragments — drawn dark, so that a
    ring broken into pieces does not look whole."""
    states = campaign.kept_states()
    if not states:
        raise MissingData("needs kept final states DIR/states/*.h5 (sweep.keep_states)")
    plt = _plt()
    from matplotlib.collections import LineCollection, PolyCollection  # noqa: PLC0415
    from matplotlib.lines import Line2D  # noqa: PLC0415
    from matplotlib.patches import Patch  # noqa: PLC0415

    thicknesses = sorted({s.thickness_index for s in states})
    rates = sorted({s.rate_index for s in states})
    width = DOUBLE_COLUMN if len(rates) > 2 else SINGLE_COLUMN
    size = width / len(rates)
    fig, axes = plt.subplots(
        len(thicknesses), len(rates), figsize=(width, size * len(thicknesses) + 0.4), squeeze=False
    )
    for ax in axes.ravel():
        ax.set_axis_off()
    for s in states:
        ax = axes[thicknesses.index(s.thickness_index)][rates.index(s.rate_index)]
        category = s.cell_category()
        polygons = s.cell_polygons()
        colors = [_fragment_shade(TYPE_COLORS[c], int(f)) if c != "powder" else TYPE_COLORS[c]
                  for c, f in zip(category, s.cell_fragment)]
        collection = PolyCollection(polygons, facecolors=colors, edgecolors=colors,
                                    linewidths=0.1)
        collection.set_gid(f"t{s.thickness_index}_r{s.rate_index}")
        collection.categories = category  # what each polygon shows (read by the tests)
        ax.add_collection(collection)
        cracks = LineCollection(fragment_boundaries(polygons, s.cell_fragment), colors="k",
                                linewidths=0.35, gid=f"cracks_t{s.thickness_index}_r{s.rate_index}")
        ax.add_collection(cracks)
        n_pieces = len(np.unique(s.cell_fragment))
        ax.set_aspect("equal")
        ax.autoscale_view()
        ax.set_title(
            f"{THICKNESS_LABEL} = {_format_number(s.thickness)}, "
            f"{RATE_LABEL} = {_format_number(s.strain_rate)}\n{n_pieces} pieces",
            fontsize=6.5,
        )
    handles = [Patch(color=TYPE_COLORS[c], label=TYPE_LABELS[c]) for c in CATEGORIES]
    handles.append(Line2D([], [], color="k", linewidth=0.6, label="crack / outline"))
    fig.subplots_adjust(bottom=0.12, wspace=0.05, hspace=0.3)
    fig.legend(handles=handles, loc="upper center", ncol=6 if len(rates) > 2 else 3,
               bbox_to_anchor=(0.5, 0.1))
    return fig


def _per_type_figure(campaign, prefix, ylabel_number, ylabel_fallback, fallback, log_y):
    plt = _plt()
    thicknesses = _per_thickness(campaign)
    fig, axes = _grid(plt, len(thicknesses))
    per_type = _type_column(campaign.points, prefix, "bulk") is not None
    for ax, t in zip(axes, thicknesses):
        p = _thickness_points(campaign, t)
        _rate_axis(ax)
        if log_y:
            ax.set_yscale("log")
        series = (
            [(c, TYPE_LABELS[c], _type_column(p, prefix, c), _type_column(p, prefix, c, "_se"))
             for c in CATEGORIES]
            if per_type
            else [(c, label, p.get(col), p.get(col + "_se")) for c, label, col in fallback]
        )
        for category, label, y, err in series:
            if y is None or not np.isfinite(y).any():
                continue
            _errorbar(ax, p["strain_rate"], y, err, color=TYPE_COLORS[category], label=label)
        _draw_boundaries(ax, campaign, t)
        ax.set_ylabel(ylabel_number if per_type else ylabel_fallback)
        ax.set_title(f"{THICKNESS_LABEL} = {_format_number(t)}")
    # One legend for all panels, below them (a boundary may be bracketed at some thicknesses
    # only).
    fig.tight_layout()
    _figure_legend(fig, axes, ncol=5)
    return fig


def draw_fractions_vs_rate(campaign):
    """Number fraction of each fragment type against the rate, per thickness, with the
    boundaries (number_fraction_T of points.csv; a table without them: the mass fractions)."""
    fallback = [
        ("spanning", "spanning", "fraction_spanning"),
        ("bulk", "non-spanning", "fraction_non_spanning"),
        ("powder", "powder", "fraction_powder"),
    ]
    return _per_type_figure(
        campaign, "number_fraction_", "number fraction", "mass fraction", fallback, log_y=False
    )


def draw_mean_mass_vs_rate(campaign):
    """Mean mass of each fragment type against the rate, per thickness, with the boundaries."""
    fallback = [
        ("spanning", "spanning", "mean_mass_spanning"),
        ("bulk", "non-spanning", "mean_mass_non_spanning"),
    ]
    label = r"$\langle m\rangle/\bar m_\mathrm{cell}$"
    return _per_type_figure(campaign, "mean_mass_", label, label, fallback, log_y=True)


def draw_totals_vs_rate(campaign):
    """Total number and mean mass of the fragments, every thickness on one axis, with α drawn."""
    plt = _plt()
    fig, (a_n, a_m) = plt.subplots(1, 2, figsize=(DOUBLE_COLUMN, 2.6))
    for k, t in enumerate(_per_thickness(campaign)):
        p = _thickness_points(campaign, t)
        color = f"C{k}"
        label = f"{THICKNESS_LABEL} = {_format_number(t)}"
        for ax in (a_n, a_m):
            _rate_axis(ax)
            ax.set_yscale("log")
        _errorbar(a_n, p["strain_rate"], p["n_total"], p.get("n_total_se"), color=color, label=label)
        _errorbar(a_m, p["strain_rate"], p["mean_mass"], p.get("mean_mass_se"), color=color, label=label)
        entry = _thickness_summary(campaign, t)
        alpha = _value(entry.get("alpha", {}).get("value"))
        fit = entry.get("alpha_fit", {})
        prefactor = _value(fit.get("prefactor"))
        lo, hi = _value(fit.get("rate_min")), _value(fit.get("rate_max"))
        if all(math.isfinite(v) for v in (alpha, prefactor, lo, hi)):
            x = np.geomspace(lo, hi, 50)
            error = _value(entry["alpha"].get("error"))
            a_m.plot(
                x, prefactor * x ** (-alpha), color=color, linestyle="--", linewidth=0.8,
                label=rf"{label}: $\alpha = {alpha:.2f} \pm {error:.2f}$", gid=f"alpha_{k}",
            )
    a_n.set_ylabel(r"fragments per run, $N$")
    a_m.set_ylabel(r"$\langle m\rangle/\bar m_\mathrm{cell}$")
    a_m.set_title(r"dashed: $\langle m\rangle = A\,\dot\varepsilon^{-\alpha}$ over its rates")
    fig.tight_layout()
    _figure_legend(fig, [a_n, a_m], ncol=4)
    return fig


def _boundary_value(entry, name):
    """A boundary of one thickness: (value or None, where) — where from summary.json's bracket."""
    value = entry.get(name)
    bracket = entry.get(name + "_bracket", {})
    where = bracket.get("where", "bracketed" if value is not None else "unknown")
    return value, where


#: The regimes' shades (white: intact).
REGIME_SHADES = ("#ffffff", "#dcebf5", "#f3e3cf", "#e0efdc", "#eeeeee")


def _column_edges(thickness):
    """The ΔR/R span of each sampled thickness on the logarithmic axis: from the geometric
    midpoint with its neighbour below to the one above (the outer ends by the same factor)."""
    t = np.asarray(thickness, float)
    if len(t) == 1:
        return np.array([t[0] / 1.25]), np.array([t[0] * 1.25])
    mid = np.sqrt(t[1:] * t[:-1])
    lo = np.concatenate([[t[0] ** 2 / mid[0]], mid])
    hi = np.concatenate([mid, [t[-1] ** 2 / mid[-1]]])
    return lo, hi


def draw_phase_diagram(campaign):
    """The four boundaries against ΔR/R; the regimes shaded in the column of each sampled
    thickness (nothing is interpolated between thicknesses) and named in the legend; a boundary
    outside the sampled rates an open triangle at the grid's edge pointing out, not a value; a
    thickness whose boundaries come out of order (ε̇_s < ε̇_f, …) flagged."""
    plt = _plt()
    from matplotlib.lines import Line2D  # noqa: PLC0415
    from matplotlib.patches import Patch  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(SINGLE_COLUMN, 2.8))
    ax.set_xscale("log")
    ax.set_yscale("log")
    rates = campaign.plan.strain_rates
    lowest, highest = float(np.min(rates)), float(np.max(rates))
    bottom, top = lowest / 2.0, highest * 4.0
    entries = [_thickness_summary(campaign, t) for t in _per_thickness(campaign)]
    thickness = np.array(_per_thickness(campaign))
    # The regime edges: a boundary outside the grid sits at the axis edge, one that does not
    # apply (nothing spans a disc) closes its regime onto the previous edge. A boundary below the
    # previous one (out of order) closes its regime too, and is flagged.
    edges = np.full((len(BOUNDARIES), len(thickness)), np.nan)
    raw = np.full((len(BOUNDARIES), len(thickness)), np.nan)
    for i, entry in enumerate(entries):
        previous = bottom
        for k, (name, _, _) in enumerate(BOUNDARIES):
            value, where = _boundary_value(entry, name)
            edge = (
                float(value) if value is not None
                else bottom if where == "below" else top if where == "above" else math.nan
            )
            # A boundary below the grid after one inside it is the disc's "nothing spans"
            # (not applicable), not an inversion: only values and "above" are ordered.
            raw[k, i] = edge if where != "below" else math.nan
            edges[k, i] = previous = max(edge, previous) if math.isfinite(edge) else previous
    column_lo, column_hi = _column_edges(thickness)
    shaded = set()
    for i in range(len(thickness)):
        lower = bottom
        for k, regime in enumerate(REGIMES):
            upper = edges[k, i] if k < len(BOUNDARIES) else top
            if upper > lower:
                ax.fill_between([column_lo[i], column_hi[i]], [lower, lower], [upper, upper],
                                color=REGIME_SHADES[k], linewidth=0, zorder=0,
                                gid=f"regime_{regime}_{i}")
                shaded.add(k)
            lower = upper
    handles = []
    for k, (name, symbol, style) in enumerate(BOUNDARIES):
        color = f"C{k}"
        x, y, lo, hi = [], [], [], []
        outside = {"below": [], "above": []}
        for t, entry in zip(thickness, entries):
            value, where = _boundary_value(entry, name)
            bracket = entry.get(name + "_bracket", {})
            if value is not None:
                x.append(t)
                y.append(float(value))
                lo.append(float(value) - _value(bracket.get("lower", value)))
                hi.append(_value(bracket.get("upper", value)) - float(value))
            elif where in ("below", "above"):
                outside[where].append(t)
        ax.errorbar(x, y, yerr=np.array([lo, hi]) if x else None, color=color, marker="o",
                    linestyle=style, gid=name)
        if x:  # the legend names what is drawn only
            handles.append(Line2D([], [], color=color, marker="o", linestyle=style, label=symbol))
        for where, ts in outside.items():
            if ts:
                # Outside the sampled rates: an open marker at the grid's edge, pointing out;
                # the boundaries side by side, so that two at one edge do not hide each other.
                edge = lowest if where == "below" else highest
                mark, = ax.plot(ts, [edge] * len(ts), marker="v" if where == "below" else "^",
                                color=color, markerfacecolor="none", linestyle="none",
                                gid=f"{name}_{where}")
                dodge(fig, [mark], k, len(BOUNDARIES), points=3.5)
                if not x:
                    handles.append(Line2D([], [], color=color, marker="^",
                                          markerfacecolor="none", linestyle="none",
                                          label=symbol + " (outside only)"))
    if any(l.get_gid() and l.get_gid().endswith(("_below", "_above")) for l in ax.lines):
        handles.append(Line2D([], [], marker="^", color="0.3", markerfacecolor="none",
                              linestyle="none", label="outside the sampled rates"))
    # Boundaries out of their order ε̇_c ≤ ε̇_sc ≤ ε̇_f ≤ ε̇_s: a cross above the column.
    flagged, why = [], []
    for i in range(len(thickness)):
        known = [(k, raw[k, i]) for k in range(len(BOUNDARIES)) if math.isfinite(raw[k, i])]
        pairs = [(a, b) for (a, va), (b, vb) in zip(known, known[1:]) if vb < va]
        if pairs:
            flagged.append(thickness[i])
            why += [f"{BOUNDARIES[b][1]} < {BOUNDARIES[a][1]}" for a, b in pairs]
    if flagged:
        label = "order inverted (" + ", ".join(dict.fromkeys(why)) + ")"
        ax.plot(flagged, [highest * 2.0] * len(flagged), marker="X", color="#b2182b",
                linestyle="none", gid="order_inverted", label=label)
        handles.append(Line2D([], [], marker="X", color="#b2182b", linestyle="none",
                              label=label))
    handles += [Patch(facecolor=REGIME_SHADES[k], edgecolor="0.6", linewidth=0.4,
                      label=REGIMES[k]) for k in sorted(shaded)]
    ax.set_ylim(bottom, top)
    _thickness_ticks(ax, thickness)
    if len(thickness) > 1:
        ax.set_xlim(column_lo[0], column_hi[-1])
    ax.set_xlabel(THICKNESS_LABEL)
    ax.set_ylabel(RATE_LABEL)
    fig.tight_layout()
    _figure_legend(fig, handles=handles, ncol=3)
    return fig


def _thickness_ticks(ax, thickness):
    """The sampled thicknesses as the ticks of a logarithmic ΔR/R axis, written plainly."""
    ax.set_xticks(thickness)
    ax.set_xticklabels([_format_number(t) for t in thickness])
    ax.xaxis.set_minor_locator(_null_locator())
    if len(thickness) > 1:
        ax.set_xlim(thickness[0] / 1.25, thickness[-1] * 1.25)


def _null_locator():
    from matplotlib.ticker import NullLocator  # noqa: PLC0415

    return NullLocator()


def _density_limits(ax, densities):
    """Log-scale limits around the histograms' densities (a fitted tail may fall far below)."""
    if densities:
        ax.set_ylim(min(densities) / 30.0, max(densities) * 5.0)


def _rates_of(campaign):
    return [float(r) for r in campaign.plan.strain_rates]


def _point_summary(entry, rate):
    for p in entry.get("points", []):
        if math.isclose(p["strain_rate"], rate, rel_tol=1e-9):
            return p
    return {}


def _rate_handles(styles, drawn, extra=()):
    """Legend entries of the rates drawn (in rate order), then `extra`."""
    from matplotlib.lines import Line2D  # noqa: PLC0415

    handles = [Line2D([], [], linestyle="none", label=_format_number(r), **styles[r])
               for r in sorted(drawn)]
    return handles + list(extra)


def _with_data(campaign, population):
    """The thicknesses whose histograms hold pieces of `population` (the others get no panel)."""
    h = campaign.histograms
    if h is None:
        raise MissingData("needs tables/histograms.csv (written by ringfrag analyze)")
    out = []
    for t in _per_thickness(campaign):
        rows = (np.isclose(h["thickness"], t, rtol=1e-9, atol=0) & (h["population"] == population)
                & (h["density"] > 0))
        if rows.any():
            out.append(t)
    return out


def draw_spanning_distributions(campaign):
    """Spanning-mass densities (spanning pieces per run per unit mass) at every rate, with the
    Weibull fit of each drawn; a thickness without spanning pieces gets no panel."""
    plt = _plt()
    from matplotlib.lines import Line2D  # noqa: PLC0415

    thicknesses = _with_data(campaign, "spanning")
    if not thicknesses:
        raise MissingData("no spanning pieces at any grid point")
    styles = rate_styles(_rates_of(campaign))
    fig, axes = _grid(plt, len(thicknesses), height_per_row=2.4)
    drawn = set()
    for ax, t in zip(axes, thicknesses):
        entry = _thickness_summary(campaign, t)
        densities = []
        for rate in _rates_of(campaign):
            m, d, e = _histogram(campaign, t, rate, "spanning")
            if len(m) == 0:
                continue
            style = styles[rate]
            ax.errorbar(m, d, yerr=e, linestyle="none", label=_format_number(rate),
                        gid=f"hist_{t}_{rate}", **style)
            drawn.add(rate)
            densities.extend(d)
            point = _point_summary(entry, rate)
            mu = _value(point.get("weibull_mu", {}).get("value"))
            lam = _value(point.get("weibull_lambda", {}).get("value"))
            if math.isfinite(mu) and math.isfinite(lam):
                x = np.geomspace(m.min() / 1.5, m.max() * 1.5, 100)
                pdf = (mu / lam) * (x / lam) ** (mu - 1) * np.exp(-((x / lam) ** mu))
                # The fit is a probability density; the histogram counts pieces per run.
                pdf *= _pieces_per_run(campaign, t, rate, "spanning")
                ax.plot(x, pdf, color=style["color"], linewidth=0.8, gid=f"weibull_{t}_{rate}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(MASS_LABEL)
        ax.set_ylabel(SPANNING_DENSITY_LABEL, fontsize=6.5)
        _density_limits(ax, densities)
        ax.set_title(f"{THICKNESS_LABEL} = {_format_number(t)}")
    fig.tight_layout()
    fits = Line2D([], [], color="0.3", linewidth=0.8, label="Weibull fit (colour of its rate)")
    _figure_legend(fig, handles=_rate_handles(styles, drawn, [fits]), ncol=7, title=RATE_LABEL)
    return fig


def draw_spanning_collapse(campaign):
    """Spanning-mass densities rescaled by ⟨m_s⟩ and σ_s of their grid point, the grid points of
    ≥ MIN_SPANNING spanning pieces only (fewer give no σ_s worth the rescaling: they fall far out
    and squash the others); a thickness without such a point gets no panel."""
    if campaign.histograms is None:
        raise MissingData("needs tables/histograms.csv (written by ringfrag analyze)")
    plt = _plt()
    styles = rate_styles(_rates_of(campaign))
    panels = []
    for t in _per_thickness(campaign):
        entry = _thickness_summary(campaign, t)
        curves = []
        for rate in _rates_of(campaign):
            scale = _point_summary(entry, rate).get("spanning_mass", {})
            mean, sigma = _value(scale.get("mean")), _value(scale.get("sigma"))
            n = _value(scale.get("n"))
            if not (math.isfinite(mean) and math.isfinite(sigma) and sigma > 0):
                continue
            if math.isfinite(n) and n < MIN_SPANNING:
                continue
            m, d, _ = _histogram(campaign, t, rate, "spanning")
            if len(m):
                curves.append((rate, (m - mean) / sigma, d * sigma))
        if curves:
            panels.append((t, curves))
    if not panels:
        raise MissingData(f"no grid point with {MIN_SPANNING} or more spanning pieces")
    fig, axes = _grid(plt, len(panels))
    drawn = set()
    for ax, (t, curves) in zip(axes, panels):
        for rate, x, y in curves:
            ax.plot(x, y, label=_format_number(rate), gid=f"collapse_{t}_{rate}", **styles[rate])
            drawn.add(rate)
        ax.set_yscale("log")
        ax.set_xlabel(r"$(m_s - \langle m_s\rangle)/\sigma_s$")
        ax.set_ylabel(r"$\sigma_s\, n_s$ (pieces per run)")
        ax.set_title(f"{THICKNESS_LABEL} = {_format_number(t)}")
    fig.tight_layout()
    _figure_legend(fig, handles=_rate_handles(styles, drawn), ncol=7,
                   title=f"{RATE_LABEL} (grid points of ≥ {MIN_SPANNING} spanning pieces)")
    return fig


def draw_spanning_scales(campaign):
    """⟨m_s⟩, m_s,min, m_s,max and σ_s against the rate with their power-law fits: one panel per
    thickness (those with spanning pieces), its legend beside it (the fitted exponents)."""
    plt = _plt()
    quantities = (
        ("mean", r"$\langle m_s\rangle$"),
        ("min", r"$m_{s,\min}$"),
        ("max", r"$m_{s,\max}$"),
        ("sigma", r"$\sigma_s$"),
    )
    panels = []
    for t in _per_thickness(campaign):
        entry = _thickness_summary(campaign, t)
        if any(math.isfinite(_value(p.get("spanning_mass", {}).get("mean")))
               for p in entry.get("points", [])):
            panels.append((t, entry))
    if not panels:
        raise MissingData("needs the spanning mass scales in summary.json (ringfrag analyze)")
    fig, grid = plt.subplots(len(panels), 1, figsize=(0.72 * DOUBLE_COLUMN, 1.9 * len(panels)),
                             squeeze=False)
    axes = list(grid[:, 0])
    for ax, (t, entry) in zip(axes, panels):
        _rate_axis(ax)
        ax.set_yscale("log")
        for k, (key, symbol) in enumerate(quantities):
            x, y = [], []
            for p in entry.get("points", []):
                v = _value(p.get("spanning_mass", {}).get(key))
                if math.isfinite(v) and v > 0:
                    x.append(p["strain_rate"])
                    y.append(v)
            if not x:
                continue
            ax.plot(x, y, marker=MARKERS[k], linestyle="none", color=f"C{k}", label=symbol,
                    gid=key)
            fit = entry.get("spanning_mass_fits", {}).get(key, {})
            exponent, prefactor = _value(fit.get("exponent")), _value(fit.get("prefactor"))
            if math.isfinite(exponent) and math.isfinite(prefactor):
                xs = np.geomspace(_value(fit["rate_min"]), _value(fit["rate_max"]), 50)
                ax.plot(xs, prefactor * xs**exponent, color=f"C{k}", linewidth=0.8,
                        label=rf"$\propto\dot\varepsilon^{{{exponent:.2f}}}$", gid=f"{key}_fit")
        ax.set_ylabel(MASS_LABEL)
        ax.set_title(f"{THICKNESS_LABEL} = {_format_number(t)}")
        _legend(ax, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0, ncol=2)
    fig.tight_layout()
    return fig


def _tau_curve(point, m, m_min):
    """n(m) ∝ m^−τ exp(−m/m0) of a grid point's fit (m0 null: the pure power law), or None."""
    tau, m0 = _value(point.get("tau")), _value(point.get("m0"))
    if not math.isfinite(tau):
        return None
    x = np.geomspace(m_min, m, 100)
    y = x ** (-tau) * (np.exp(-x / m0) if math.isfinite(m0) else 1.0)
    return x, y


def draw_mass_distributions(campaign):
    """Non-spanning mass densities (fragments per run per unit mass) with the τ fit of each rate
    drawn (not a fit at its bound) and a τ = 3/2 guide; a thickness without non-spanning pieces
    gets no panel."""
    plt = _plt()
    from matplotlib.lines import Line2D  # noqa: PLC0415

    thicknesses = _with_data(campaign, "non_spanning")
    if not thicknesses:
        raise MissingData("no non-spanning pieces at any grid point")
    styles = rate_styles(_rates_of(campaign))
    fig, axes = _grid(plt, len(thicknesses), height_per_row=2.4)
    m_min = float(campaign.summary.get("tau_min_mass", 1.0))
    drawn, any_bound = set(), False
    for ax, t in zip(axes, thicknesses):
        entry = _thickness_summary(campaign, t)
        densities = []
        anchor, largest = None, None  # the guide: from the highest density at m ≥ m_min
        for rate in _rates_of(campaign):
            m, d, e = _histogram(campaign, t, rate, "non_spanning")
            if len(m) == 0:
                continue
            style = styles[rate]
            ax.errorbar(m, d, yerr=e, linestyle="none", label=_format_number(rate),
                        gid=f"hist_{t}_{rate}", **style)
            drawn.add(rate)
            densities.extend(d)
            if (m >= m_min).any():
                anchor = max(anchor or 0.0, float(d[m >= m_min].max()))
                largest = max(largest or 0.0, float(m.max()))
            point = _point_summary(entry, rate)
            if point_tau_at_bound(campaign, t, rate, _value(point.get("tau"))):
                any_bound = True  # a fit at its bound is no τ: no line drawn
                continue
            # The fit's window starts at its own xmin (chosen above tau_min_mass).
            xmin = _value(((point or {}).get("tau_fit") or {}).get("xmin"))
            xmin = xmin if math.isfinite(xmin) else m_min
            curve = _tau_curve(point, m.max(), xmin)
            fitted = m >= xmin
            if curve is not None and fitted.any():
                # The fit is a density of the masses ≥ xmin: scaled to the histogram's bins there.
                x, y = curve
                scale = np.sum(d[fitted] * m[fitted]) / np.sum(np.interp(m[fitted], x, y) * m[fitted])
                ax.plot(x, y * scale, color=style["color"], linewidth=0.8, gid=f"tau_{t}_{rate}")
        if anchor is not None:
            x = np.geomspace(m_min, max(largest, 10 * m_min), 10)
            ax.plot(x, anchor * (x / m_min) ** -1.5, color="k", linestyle=":", linewidth=0.8,
                    label=r"$\tau = 3/2$", gid="guide")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(MASS_LABEL)
        ax.set_ylabel(DENSITY_LABEL, fontsize=6.5)
        _density_limits(ax, densities)
        ax.set_title(f"{THICKNESS_LABEL} = {_format_number(t)}")
    fig.tight_layout()
    extra = [Line2D([], [], color="0.3", linewidth=0.8,
                    label=r"$\tau$ fit over $m \geq x_\mathrm{min}$ (colour of its rate)"
                    + ("; none at its bound" if any_bound else "")),
             Line2D([], [], color="k", linestyle=":", linewidth=0.8, label=r"$\tau = 3/2$")]
    _figure_legend(fig, handles=_rate_handles(styles, drawn, extra), ncol=7, title=RATE_LABEL)
    return fig


def draw_tau_vs_rate(campaign):
    """τ of the non-spanning masses against the rate, every thickness, with τ = 3/2; a fit at its
    bound an arrow at the bound, not a value (tau_series)."""
    plt = _plt()
    from matplotlib.lines import Line2D  # noqa: PLC0415

    fig, ax = plt.subplots(figsize=(SINGLE_COLUMN, 2.6))
    _rate_axis(ax)
    thicknesses = _per_thickness(campaign)
    handles = []
    for k, t in enumerate(thicknesses):
        label = f"{THICKNESS_LABEL} = {_format_number(t)}"
        tau_series(ax, campaign, t, f"C{k}", MARKERS[k % len(MARKERS)], label, fig, k,
                   len(thicknesses))
        handles.append(Line2D([], [], color=f"C{k}", marker=MARKERS[k % len(MARKERS)],
                              label=label))
    ax.axhline(1.5, color="k", linestyle=":", linewidth=0.8, label=r"$\tau = 3/2$")
    handles.append(Line2D([], [], color="k", linestyle=":", linewidth=0.8, label=r"$\tau = 3/2$"))
    if any(str(l.get_gid()).endswith("bound") for l in ax.lines):
        handles.append(at_bound_handle())
    ax.set_ylabel(r"$\tau$")
    fig.tight_layout()
    _figure_legend(fig, handles=handles, ncol=2)
    return fig


def draw_collapse(campaign):
    """S against the rate for every thickness, and against ε̇·(ΔR/R)^ν with the fitted ν (that
    panel left out when no ν was fitted)."""
    plt = _plt()
    nu = _value(campaign.summary.get("nu_collapse", {}).get("value"))
    nu_error = _value(campaign.summary.get("nu_collapse", {}).get("error"))
    if math.isfinite(nu):
        fig, (a_s, a_c) = plt.subplots(1, 2, figsize=(DOUBLE_COLUMN, 2.6))
    else:
        fig, a_s = plt.subplots(figsize=(SINGLE_COLUMN, 2.6))
        a_c = None
    for k, t in enumerate(_per_thickness(campaign)):
        p = _thickness_points(campaign, t)
        label = f"{THICKNESS_LABEL} = {_format_number(t)}"
        marker = MARKERS[k % len(MARKERS)]
        _errorbar(a_s, p["strain_rate"], p["S"], p.get("S_se"), color=f"C{k}", marker=marker,
                  label=label)
        if a_c is not None:
            _errorbar(a_c, p["strain_rate"] * t**nu, p["S"], p.get("S_se"), color=f"C{k}",
                      marker=marker, label=label)
    _rate_axis(a_s)
    a_s.set_ylabel(r"$S$")
    if a_c is not None:
        a_c.set_xscale("log")
        a_c.set_ylabel(r"$S$")
        a_c.set_xlabel(r"$(\dot\varepsilon R/v_e)\,(\Delta R/R)^{\nu}$")
        a_c.set_title(rf"$\nu = {nu:.2f} \pm {nu_error:.2f}$")
    else:
        a_s.set_title(r"no $\nu$ fitted: no collapse drawn")
    fig.tight_layout()
    _figure_legend(fig, [a_s], ncol=4)
    return fig


#: Every figure of a campaign, by name, in the order they are drawn.
CAMPAIGN_FIGURES = {
    "final_states": draw_final_states,
    "fractions_vs_rate": draw_fractions_vs_rate,
    "mean_mass_vs_rate": draw_mean_mass_vs_rate,
    "totals_vs_rate": draw_totals_vs_rate,
    "phase_diagram": draw_phase_diagram,
    "spanning_distributions": draw_spanning_distributions,
    "spanning_collapse": draw_spanning_collapse,
    "spanning_scales": draw_spanning_scales,
    "mass_distributions": draw_mass_distributions,
    "tau_vs_rate": draw_tau_vs_rate,
    "collapse": draw_collapse,
}
