# SPDX-License-Identifier: GPL-3.0-or-later
"""A finite-size study: the same thicknesses at several ring radii R, each a finished campaign
(``ringfrag sweep`` / ``analyze``), side by side, with what extrapolates to large R.

Usage::

    python3 -m ringfrag.finite_size --out DIR CAMPAIGN [CAMPAIGN ...] [--format png,pdf]

Each campaign directory gives its R (``sweep.toml``, ``[ring] R``) and its ``summary.json``; the
campaigns must have different radii. For every thickness that two or more campaigns share and
every quantity (the four characteristic rates, τ of the planar regime, α, the Weibull shape μ of
the spanning masses) and for the campaign-wide ν (collapse and direct fit), the study lists the
value and its uncertainty at each R and fits

* ``X(R) = X_inf + a l0/R`` (exponents: τ, α, μ, ν), or
* ``ln X(R) = ln X_inf + a l0/R`` (the characteristic rates, which span decades),

by weighted least squares with the stated uncertainties: the leading correction of a lattice
of cell size l0 in a body ΔR = (ΔR/R) R cells thick. For the rates also the exponent β of
X ∝ R^β (ln X against ln R): a rate set by the ring (its breathing, its thickness) has β ≈ 0 in
the normalised units ε̇R/v_e, a rate set by the cell scale (a fixed ε̇ l0/v_e) has β ≈ 1, and
then the 1/R extrapolation is not a limit but a symptom. With three or more radii the fit has
residual degrees of freedom and its χ² is reported (a large χ² per degree of freedom says the
1/R form does not describe the data); with two radii the line through both is reported as the
trend, without a χ². Nothing is extrapolated from a single radius.

Uncertainties: a characteristic rate's is its bootstrap standard error over realisations
combined with the width of its bracket (a rate interpolated between sampled rates a factor r
apart is known to about ln r/√12 in ln ε̇, the standard deviation of a uniform position in the
bracket); an exponent's is the error its campaign reports. μ of a thickness is the
inverse-variance mean of the per-point Weibull shapes of the segmentation range (points between
ε̇_c and ε̇_sc whose fit has at least ``MIN_SPANNING`` spanning masses; all points with such a
fit when the thickness has no ε̇_sc), reported with the spread (standard deviation) of those
shapes: a robust shape has a spread comparable to the shapes' errors.

Writes ``DIR/finite_size.json`` (every value and fit), ``DIR/finite_size.csv`` (one row per
quantity, thickness and R), ``DIR/finite_size.md`` (the same as a Markdown table, for the docs)
and ``DIR/plots/finite_size.{png,pdf}``. Exit status: 0 written, 2 a
bad campaign directory or argument (one line naming it), 3 numpy or matplotlib missing.
"""

import argparse
import csv
import json
import math
import os
import sys
import tomllib

from ringfrag.files import write_atomically
from ringfrag.fit_rules import MIN_SPANNING, tau_at_bound

def fit_at_bound(fit):
    """Whether a τ fit of summary.json ran to its bound: its own `tau_at_bound` (written since
    2026-12-22), else its value tested against the search interval (older summaries)."""
    if "tau_at_bound" in fit:
        return bool(fit["tau_at_bound"])
    return is_finite_number(fit.get("value")) and tau_at_bound(fit["value"])


#: The per-thickness quantities: name, symbol, whether extrapolated in ln (rates) or linearly.
THICKNESS_QUANTITIES = (
    ("rate_c", r"$\dot\varepsilon_c$", "log"),
    ("rate_sc", r"$\dot\varepsilon_{sc}$", "log"),
    ("rate_f", r"$\dot\varepsilon_f$", "log"),
    ("rate_s", r"$\dot\varepsilon_s$", "log"),
    ("tau_planar", r"$\tau$ (planar)", "linear"),
    ("alpha", r"$\alpha$", "linear"),
    ("weibull_mu", r"Weibull $\mu$", "linear"),
)
#: The campaign-wide quantities (thickness None in the tables).
CAMPAIGN_QUANTITIES = (
    ("nu_collapse", r"$\nu$ (collapse)", "linear"),
    ("nu_direct", r"$\nu$ (direct)", "linear"),
)


class StudyError(Exception):
    """A campaign directory or argument the study cannot use; the message names it."""


# --- reading ------------------------------------------------------------------------------------


def is_finite_number(v):
    return isinstance(v, (int, float)) and math.isfinite(v)


def rate_with_ln_error(entry, name):
    """(value, error of ln value) of a characteristic rate, or None when it has none."""
    value = entry.get(name)
    if not is_finite_number(value) or value <= 0.0:
        return None
    se = (entry.get(f"{name}_uncertainty") or {}).get("standard_error")
    ratio = (entry.get(f"{name}_bracket") or {}).get("ratio")
    var = (se / value) ** 2 if is_finite_number(se) else 0.0
    if is_finite_number(ratio) and ratio > 1.0:
        var += math.log(ratio) ** 2 / 12.0
    return value, math.sqrt(var)


def _fit_of(fit):
    """(value, error) of a {"value", "error"} fit, or None without a finite value and error."""
    if not isinstance(fit, dict) or not is_finite_number(fit.get("value")):
        return None
    error = fit.get("error")
    return fit["value"], (error if is_finite_number(error) and error > 0.0 else None)


def segmentation_weibull_shape(entry):
    """Inverse-variance mean of the segmentation range's per-point Weibull shapes, its error,
    and the spread (standard deviation) of those shapes and their count: (mean, error, spread,
    n), or None."""
    low = entry.get("rate_c") if is_finite_number(entry.get("rate_c")) else -math.inf
    high = entry.get("rate_sc") if is_finite_number(entry.get("rate_sc")) else math.inf
    shapes = []
    for point in entry.get("points", []):
        mu = (point.get("weibull_mu") or {})
        n = (point.get("spanning_mass") or {}).get("n", 0)
        if not (is_finite_number(mu.get("value")) and is_finite_number(mu.get("error"))
                and mu["error"] > 0.0):
            continue
        if n < MIN_SPANNING or not low <= point["strain_rate"] <= high:
            continue
        shapes.append((mu["value"], mu["error"]))
    if not shapes:
        return None
    weights = sum(1.0 / e**2 for _, e in shapes)
    mean = sum(v / e**2 for v, e in shapes) / weights
    plain = sum(v for v, _ in shapes) / len(shapes)
    spread = math.sqrt(sum((v - plain) ** 2 for v, _ in shapes) / len(shapes))
    return mean, 1.0 / math.sqrt(weights), spread, len(shapes)


def thickness_quantities(entry):
    """{name: (value, error) or None} of one entry of summary.json's per_thickness. A rate's
    error is that of its natural logarithm; a τ at the bound of its fit is None."""
    out = {name: rate_with_ln_error(entry, name)
           for name in ("rate_c", "rate_sc", "rate_f", "rate_s")}
    out["tau_planar"] = _fit_of(entry.get("tau_planar"))
    if out["tau_planar"] is not None and fit_at_bound(entry["tau_planar"]):
        out["tau_planar"] = None  # the fit ran to its bound
    out["alpha"] = _fit_of(entry.get("alpha"))
    mu = segmentation_weibull_shape(entry)
    out["weibull_mu"] = mu[:2] if mu else None
    out["weibull_mu_points"] = {"spread": mu[2], "rates": mu[3]} if mu else None
    return out


def read_campaign_summary(path):
    """(R, summary dict) of a campaign directory; StudyError names what is missing."""
    toml_path = os.path.join(path, "sweep.toml")
    summary_path = os.path.join(path, "summary.json")
    for needed in (toml_path, summary_path):
        if not os.path.isfile(needed):
            raise StudyError(f"{path}: not a finished campaign ({os.path.basename(needed)} "
                             "missing; run `ringfrag analyze` on it)")
    try:
        with open(toml_path, "rb") as f:
            radius = tomllib.load(f)["ring"]["R"]
        with open(summary_path, encoding="utf-8") as f:
            summary = json.load(f)
    except (OSError, ValueError, KeyError) as why:
        raise StudyError(f"{path}: cannot read the campaign ({why})") from None
    if not is_finite_number(radius) or radius <= 0.0:
        raise StudyError(f"{path}: ring.R is not a positive number")
    return float(radius), summary


# --- the fit ------------------------------------------------------------------------------------


def weighted_line(xs, ys, errors):
    """Weighted least squares of ys = b + a xs: {intercept, intercept_error, slope,
    slope_error, chi2 (None without a residual degree of freedom), dof, weighted}, or None with
    fewer than two distinct xs. Points without an error get the mean of the others' (equal
    weights when none has one)."""
    known = [e for e in errors if e is not None and e > 0.0]
    fallback = sum(known) / len(known) if known else 1.0
    sigma = [e if e is not None and e > 0.0 else fallback for e in errors]
    if len(set(xs)) < 2:
        return None
    w = [1.0 / s**2 for s in sigma]
    sw = sum(w)
    sx = sum(wi * x for wi, x in zip(w, xs))
    sy = sum(wi * y for wi, y in zip(w, ys))
    sxx = sum(wi * x * x for wi, x in zip(w, xs))
    sxy = sum(wi * x * y for wi, x, y in zip(w, xs, ys))
    det = sw * sxx - sx * sx
    slope = (sw * sxy - sx * sy) / det
    intercept = (sxx * sy - sx * sxy) / det
    chi2 = sum(wi * (y - intercept - slope * x) ** 2 for wi, x, y in zip(w, xs, ys))
    dof = len(xs) - 2
    return {
        "intercept": intercept,
        "intercept_error": math.sqrt(sxx / det),
        "slope": slope,
        "slope_error": math.sqrt(sw / det),
        "chi2": chi2 if dof > 0 else None,
        "dof": dof,
        "weighted": bool(known),
    }


def fit_inverse_radius(radii, values, errors):
    """Weighted least squares of values = b + a / R (see weighted_line), or None with fewer
    than two distinct radii."""
    return weighted_line([1.0 / r for r in radii], values, errors)


def radius_exponent(radii, values, ln_errors):
    """The exponent β of X ∝ R^β: weighted least squares of ln X against ln R, (β, its error),
    or None with fewer than two distinct radii. A quantity set by the cell scale l0 rather than
    by the ring has β = 1 in units of v_e/R (ε̇ R/v_e = (ε̇ l0/v_e) R/l0); one set by the ring,
    β = 0."""
    fit = weighted_line([math.log(r) for r in radii], [math.log(v) for v in values], ln_errors)
    return None if fit is None else (fit["slope"], fit["slope_error"])


def _series(name, scale, thickness, points):
    """The study's entry of one quantity at one thickness: per-R values and the fit."""
    points = sorted(points)
    entry = {
        "quantity": name,
        "thickness": thickness,
        "scale": scale,
        "R": [p[0] for p in points],
        "value": [p[1] for p in points],
        "error": [p[2] for p in points],
        "fit": None,
    }
    if len(points) >= 2:
        if scale == "log":
            ys = [math.log(v) for v in entry["value"]]
            fit = fit_inverse_radius(entry["R"], ys, entry["error"])
            if fit:
                fit["extrapolated"] = math.exp(fit["intercept"])
                fit["extrapolated_factor"] = math.exp(fit["intercept_error"])
                fit["radius_exponent"], fit["radius_exponent_error"] = radius_exponent(
                    entry["R"], entry["value"], entry["error"])
        else:
            fit = fit_inverse_radius(entry["R"], entry["value"], entry["error"])
            if fit:
                fit["extrapolated"] = fit["intercept"]
        entry["fit"] = fit
    return entry


def study(campaign_dirs):
    """The finite-size study of the campaign directories: a dict (written as finite_size.json)
    with the radii, the shared thicknesses and one series per quantity and thickness."""
    if len(campaign_dirs) < 2:
        raise StudyError("a finite-size study needs campaigns at two or more radii")
    campaigns = [(d,) + read_campaign_summary(d) for d in campaign_dirs]
    radii = [c[1] for c in campaigns]
    for i, r in enumerate(radii):
        if r in radii[:i]:
            raise StudyError(f"{campaigns[i][0]}: R = {r:g} again (each campaign one radius)")
    by_thickness = {}
    for path, radius, summary in campaigns:
        for entry in summary.get("per_thickness", []):
            q = thickness_quantities(entry)
            by_thickness.setdefault(round(entry["thickness"], 12), {})[radius] = q
    shared = sorted(t for t, at in by_thickness.items() if len(at) >= 2)
    series = []
    for name, _, scale in THICKNESS_QUANTITIES:
        for t in shared:
            points = [(r, q[name][0], q[name][1]) for r, q in by_thickness[t].items()
                      if q[name] is not None]
            entry = _series(name, scale, t, points)
            if name == "weibull_mu":  # the spread of the per-rate shapes behind each mean
                at = by_thickness[t]
                entry["points"] = [at[r]["weibull_mu_points"] for r in entry["R"]]
            series.append(entry)
    for name, _, scale in CAMPAIGN_QUANTITIES:
        points = []
        for _, radius, summary in campaigns:
            # ν rests on the shattering rates: a campaign with ε̇_s at fewer than two
            # thicknesses (no direct fit) has a collapse of curves that never shatter
            if _fit_of(summary.get("nu_direct")) is None:
                continue
            fit = _fit_of(summary.get(name))
            if fit is not None:
                points.append((radius, fit[0], fit[1]))
        series.append(_series(name, scale, None, points))
    return {
        "campaigns": [{"dir": os.path.abspath(p), "R": r,
                       "realizations": s.get("realizations"),
                       "thicknesses": s.get("thicknesses"),
                       "refined": (s.get("refinement") or {}).get("enabled", False),
                       "commit": (s.get("provenance") or {}).get("commit")}
                      for p, r, s in campaigns],
        "radii": sorted(radii),
        "thicknesses": shared,
        "min_spanning": MIN_SPANNING,
        "series": series,
    }


# --- writing ------------------------------------------------------------------------------------


def write_tables(result, out):
    """finite_size.json and finite_size.csv in out."""
    os.makedirs(out, exist_ok=True)
    write_atomically(os.path.join(out, "finite_size.json"),
                      lambda f: json.dump(result, f, indent=1, sort_keys=True))

    def rows(f):
        writer = csv.writer(f)
        writer.writerow(["quantity", "thickness", "R", "value", "error", "error_of",
                         "extrapolated", "extrapolated_error", "slope", "slope_error", "chi2",
                         "dof"])
        for s in result["series"]:
            fit = s["fit"] or {}
            if s["scale"] == "log":
                extra_error = (fit["extrapolated"] * (fit["extrapolated_factor"] - 1.0)
                               if fit else None)
            else:
                extra_error = fit.get("intercept_error")
            for r, v, e in zip(s["R"], s["value"], s["error"]):
                writer.writerow([s["quantity"], "" if s["thickness"] is None else s["thickness"],
                                 r, v, "" if e is None else e,
                                 "ln" if s["scale"] == "log" else "value",
                                 fit.get("extrapolated", ""),
                                 "" if extra_error is None else extra_error,
                                 fit.get("slope", ""), fit.get("slope_error", ""),
                                 "" if fit.get("chi2") is None else fit["chi2"],
                                 fit.get("dof", "")])

    write_atomically(os.path.join(out, "finite_size.csv"), rows)


def _format(value, error, scale):
    if value is None:
        return "—"
    if scale == "log":
        text = f"{value:.3g}"
        return text + (f" (±{100.0 * (math.exp(error) - 1.0):.0f} %)" if error else "")
    return f"{value:.3g}" + (f" ± {error:.2g}" if error else "")


def markdown(result):
    """The study as a Markdown table: one row per quantity and thickness, one column per R,
    then the extrapolation to l0/R = 0, the fit's chi2/dof and, for the rates, the exponent β of
    X ∝ R^β (a rate's uncertainty as a percentage: its error in ln). Quantities without a
    value at any radius are left out."""
    symbols = {name: symbol for name, symbol, _ in THICKNESS_QUANTITIES + CAMPAIGN_QUANTITIES}
    radii = result["radii"]
    lines = ["| quantity | ΔR/R | " + " | ".join(f"R = {r:g}" for r in radii)
             + " | extrapolated (l0/R → 0) | χ²/dof | β of X ∝ R^β |",
             "|---|---|" + "---|" * len(radii) + "---|---|---|"]
    for s in result["series"]:
        if not s["R"]:
            continue  # no value at any radius
        at = {r: (v, e) for r, v, e in zip(s["R"], s["value"], s["error"])}
        cells = [_format(*at[r], s["scale"]) if r in at else "—" for r in radii]
        for k, detail in enumerate(s.get("points") or []):
            cells[radii.index(s["R"][k])] += (f" (spread {detail['spread']:.2g}, "
                                              f"{detail['rates']} rates)")
        fit = s["fit"]
        if fit is None:
            extrapolated, chi2 = "—", "—"
        elif s["scale"] == "log":
            extrapolated = _format(fit["extrapolated"], fit["intercept_error"], "log")
        else:
            extrapolated = _format(fit["extrapolated"], fit["intercept_error"], "linear")
        if fit is not None:
            chi2 = f"{fit['chi2'] / fit['dof']:.2g}" if fit["dof"] > 0 else "(2 radii)"
        beta = (f"{fit['radius_exponent']:+.2f} ± {fit['radius_exponent_error']:.2f}"
                if fit and "radius_exponent" in fit else "—")
        thickness = "all" if s["thickness"] is None else f"{s['thickness']:g}"
        lines.append(f"| {symbols[s['quantity']]} | {thickness} | " + " | ".join(cells)
                     + f" | {extrapolated} | {chi2} | {beta} |")
    return "\n".join(lines) + "\n"


def draw(result):
    """The figure: one panel per quantity against l0/R, one colour per thickness, the fitted
    line from the largest 1/R to 0 (the extrapolation) dashed."""
    from ringfrag import figures  # matplotlib only here: the tables need none

    plt = figures._plt()
    panels = [q for q in THICKNESS_QUANTITIES] + [("nu", r"$\nu$", "linear")]
    fig, axes = figures._grid(plt, len(panels), height_per_row=2.6)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    x_max = 1.15 / min(result["radii"])
    for ax, (name, symbol, scale) in zip(axes, panels):
        wanted = ("nu_collapse", "nu_direct") if name == "nu" else (name,)
        drawn = False
        for k, s in enumerate(x for x in result["series"] if x["quantity"] in wanted):
            if not s["R"]:
                continue
            colour = colours[k % len(colours)]
            label = (s["quantity"].replace("nu_", "") if s["thickness"] is None
                     else f"{s['thickness']:g}")
            xs = [1.0 / r for r in s["R"]]
            if scale == "log":
                ys = s["value"]
                lower = [v * (1.0 - math.exp(-(e or 0.0))) for v, e in zip(ys, s["error"])]
                upper = [v * (math.exp(e or 0.0) - 1.0) for v, e in zip(ys, s["error"])]
                err = [lower, upper]
            else:
                ys = s["value"]
                err = [e or 0.0 for e in s["error"]]
            ax.errorbar(xs, ys, yerr=err, marker="o", ls="none", color=colour, label=label,
                        capsize=2)
            fit = s["fit"]
            if fit:
                line_x = [0.0, max(xs)]
                line_y = [fit["intercept"] + fit["slope"] * x for x in line_x]
                if scale == "log":
                    line_y = [math.exp(y) for y in line_y]
                ax.plot(line_x, line_y, ls=(0, (4, 2)), color=colour, lw=0.8)
            drawn = True
        if scale == "log":
            ax.set_yscale("log")
        ax.set_xlim(0.0, x_max)
        ax.set_xlabel(r"$l_0/R$")
        ax.set_ylabel(symbol)
        if drawn:
            ax.legend(title=None if name == "nu" else figures.THICKNESS_LABEL, fontsize=6)
    for ax in axes[len(panels):]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m ringfrag.finite_size",
        description="A finite-size study of ringfrag campaigns at several ring radii.")
    parser.add_argument("campaigns", nargs="+", help="campaign directories, one per radius")
    parser.add_argument("--out", required=True, help="directory of the study's tables and plot")
    parser.add_argument("--format", default="png,pdf", help="comma-separated figure formats")
    args = parser.parse_args(argv)
    try:
        result = study(args.campaigns)
    except StudyError as why:
        print(f"ringfrag: finite size: {why}", file=sys.stderr)
        return 2
    write_tables(result, args.out)
    write_atomically(os.path.join(args.out, "finite_size.md"),
                      lambda f: f.write(markdown(result)))
    try:
        from ringfrag.draw import save_figure
        fig = draw(result)
    except ImportError as missing:
        print(f"ringfrag: finite-size figure not drawn: {missing.name or missing} is not "
              "installed (the tables are written)", file=sys.stderr)
        return 3
    formats = [f for f in args.format.split(",") if f]
    save_figure(fig, os.path.join(args.out, "plots"), "finite_size", formats)
    print(f"ringfrag: finite-size study of R = "
          f"{', '.join(f'{r:g}' for r in result['radii'])} at thicknesses "
          f"{', '.join(f'{t:g}' for t in result['thicknesses'])} in {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
