# SPDX-License-Identifier: GPL-3.0-or-later
"""The model variants screening table: one row per DEM (or FEM) campaign, side by side, with the
numbers that tell model variants apart at a glance (the characteristic rates as ratios to the
threshold, S, τ, α, μ, the spanning share, ν, late breaks, the cost) and how many of the
reference study's claims each variant reproduces (ringfrag.reproduction).

Usage::

    python3 -m ringfrag.screening DIR [DIR ...] [--out DIR_OUT]

prints the Markdown table and its key (and writes ``DIR_OUT/screening.md`` and
``DIR_OUT/screening.json`` with ``--out``). Each DIR is a campaign directory of ``ringfrag
sweep`` / ``analyze`` (its ``sweep.toml``, ``summary.json``, ``tables/points.csv`` and, for the
wall time, ``timing.json``), one row named by its basename, or a comparison directory of
``ringfrag compare`` (its ``compare.toml`` and one campaign subdirectory per arm), one row per
arm named by the arm, in the order of the arms in ``compare.toml``. Exit status: 0 written, 2 a
bad directory (one line naming it).

Every per-thickness cell lists its values in the order of the row's ΔR/R cell, "—" where the
campaign has none. The numbers are those of ringfrag.reproduction, read the same way:

* ε̇_c, and W = ε̇_sc/ε̇_c, ε̇_f/ε̇_c, ε̇_s/ε̇_c from summary.json; a rate above the grid's highest
  rate (its bracket ``where = "above"``) gives ">X", X the highest rate over ε̇_c;
* S = 1 − s at the highest rate of each thickness (``tables/points.csv``, as the claim
  ``complete_shattering`` reads it);
* τ of the planar regime and α per thickness (a τ at the bound of its fit marked "*", see
  finite_size.fit_at_bound);
* the mean over the ring thicknesses of the Weibull shape μ of each ring's segmentation range
  (finite_size.segmentation_weibull_shape, the rings with shapes at three or more rates, as
  the claim ``weibull_robust`` takes them);
* the spanning share of the fragments at the grid point that the claim
  ``spanning_above_threshold`` takes (the first rate above ε̇_c at which every realisation
  broke), per ring: with single-cell fragments (powder) counted (``number_fraction_spanning``)
  and without them, ``number_fraction_spanning / (1 − number_fraction_powder)``. The second is
  a ratio of the realisations' mean fractions (points.csv has no per-run numbers) and counts a
  one-cell spanning fragment (possible in the thinnest rings) in its numerator; "—" without a
  ``number_fraction_powder`` column;
* ν of the collapse and of the direct fit (summary.json);
* the late-break fraction: the mean over the campaign's runs of each run's fraction of breaks
  after 2 R/v_e (points.csv's ``late_break_fraction``, the grid points weighted by their
  finished realisations); a campaign whose runs do not report it (the FEM) has "—", and the
  column is left out of the table when no campaign's points.csv has the column;
* the wall time of the campaign (``timing.json``, ``wall_time_s``; "—" without the file; a
  campaign resumed in a later session has the wall time of that session alone, its number of
  runs then in brackets) and its finished runs (summary.json);
* the counts of the verdicts of reproduction.check over the campaign alone: reproduced /
  partly / not reproduced / undecided.
"""

import json
import math
import os
import sys
import tomllib

from ringfrag import reproduction
from ringfrag.files import table_tool_main
from ringfrag.finite_size import (
    StudyError,
    _fit_of,
    fit_at_bound,
    is_finite_number,
    rate_with_ln_error,
)

#: The verdicts of reproduction.check, in the order of the table's last column.
VERDICTS = ("reproduced", "partly", "not reproduced", "undecided")
#: The rates given as ratios to ε̇_c: key of the JSON, rate of summary.json.
RATIOS = (("W", "rate_sc"), ("f_over_c", "rate_f"), ("s_over_c", "rate_s"))
LATE_BREAK_COLUMN = "late_break_fraction"
POWDER_COLUMN = "number_fraction_powder"


# --- the variants -------------------------------------------------------------------------------


def variants(dirs):
    """[(row name, campaign directory)] of the directories given: a comparison directory (one
    with compare.toml) gives its arms in compare.toml's order, a campaign directory itself."""
    out = []
    for path in dirs:
        if os.path.isfile(os.path.join(path, "compare.toml")):
            out += [(arm, os.path.join(path, arm)) for arm in comparison_arms(path)]
        else:
            out.append((os.path.basename(os.path.normpath(path)), path))
    return out


def comparison_arms(path):
    """The arm names of a comparison directory, in the order of its [compare.arms.*] tables."""
    toml_path = os.path.join(path, "compare.toml")
    try:
        with open(toml_path, "rb") as f:
            document = tomllib.load(f)
    except (OSError, ValueError) as why:
        raise StudyError(f"{path}: cannot read compare.toml ({why})") from None
    arms = (document.get("compare") or {}).get("arms") or {}
    names = [name for name, arm in arms.items() if isinstance(arm, dict)]
    if not names:
        raise StudyError(f"{path}: compare.toml names no arm ([compare.arms.NAME])")
    return names


# --- the numbers of one campaign ----------------------------------------------------------------


def _rate(entry, name):
    """{"value", "ln_error", "above_grid"} of a characteristic rate: its value, or (above_grid
    true) the highest rate of the grid when its bracket lies above the grid; None otherwise."""
    rate = rate_with_ln_error(entry, name)
    if rate is not None:
        return {"value": rate[0], "ln_error": rate[1], "above_grid": False}
    bracket = entry.get(f"{name}_bracket") or {}
    if bracket.get("where") == "above" and is_finite_number(bracket.get("lower")):
        return {"value": bracket["lower"], "ln_error": None, "above_grid": True}
    return None


def _ratio(entry, name):
    """The rate `name` over ε̇_c as _rate gives it (the error that of its ln), or None."""
    rate, threshold = _rate(entry, name), _rate(entry, "rate_c")
    if rate is None or threshold is None or threshold["above_grid"]:
        return None
    error = (math.hypot(rate["ln_error"], threshold["ln_error"])
             if rate["ln_error"] is not None else None)
    return {"value": rate["value"] / threshold["value"], "ln_error": error,
            "above_grid": rate["above_grid"]}


def _fit(fit):
    """{"value", "error"} of a summary.json fit with a finite value (finite_size._fit_of), or
    None."""
    value = _fit_of(fit)
    return None if value is None else {"value": value[0], "error": value[1]}


def _top_rate_s(c, entry):
    """{"rate", "value", "error"} of S at the highest rate of a thickness, or None."""
    rows = c.rows_at(entry["thickness"])
    if not rows or reproduction._number(rows[-1], "S") is None:
        return None
    return {"rate": float(rows[-1]["strain_rate"]), "value": reproduction._number(rows[-1], "S"),
            "error": reproduction._number(rows[-1], "S_se")}


def _tau(entry):
    tau = _fit(entry.get("tau_planar"))
    if tau is not None:
        tau["at_bound"] = fit_at_bound(entry["tau_planar"])
    return tau


def _weibull(c):
    """{"mean", "per_thickness": [{thickness, mu, error, spread, rates}]}: the rings' μ as the
    claim weibull_robust takes them (reproduction.weibull_shapes) and their plain mean (None
    without any)."""
    shapes = [{"thickness": t, "mu": mu, "error": error, "spread": spread, "rates": rates}
              for t, mu, error, spread, rates in reproduction.weibull_shapes(c)]
    mean = sum(s["mu"] for s in shapes) / len(shapes) if shapes else None
    return {"mean": mean, "per_thickness": shapes}


def _spanning(row):
    """{"rate", "share", "share_se", "share_without_powder"} of a points.csv row."""
    share = reproduction._number(row, "number_fraction_spanning")
    powder = reproduction._number(row, POWDER_COLUMN)
    return {"rate": float(row["strain_rate"]), "share": share,
            "share_se": reproduction._number(row, "number_fraction_spanning_se"),
            "share_without_powder": (share / (1.0 - powder)
                                     if powder is not None and powder < 1.0 else None)}


def _late_breaks(c):
    """The realisation-weighted mean of points.csv's late_break_fraction, or None."""
    pairs = [(reproduction._number(r, "realizations"), reproduction._number(r, LATE_BREAK_COLUMN))
             for r in c.points]
    pairs = [(w if w is not None else 1.0, v) for w, v in pairs if v is not None]
    weight = sum(w for w, _ in pairs)
    return sum(w * v for w, v in pairs) / weight if weight > 0.0 else None


def _timing(path):
    """timing.json of a campaign, {} without one."""
    timing_path = os.path.join(path, "timing.json")
    if not os.path.isfile(timing_path):
        return {}
    try:
        with open(timing_path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, ValueError) as why:
        raise StudyError(f"{path}: cannot read timing.json ({why})") from None


def variant(name, path):
    """The screening row of one campaign directory: a dict (one entry of screening.json)."""
    c = reproduction.Campaign(path)
    claims = reproduction.check_campaigns([c])["claims"]
    verdicts = {claim["claim"]: claim["results"][0]["verdict"] for claim in claims}
    spanning = reproduction.spanning_rows(c)
    timing = _timing(path)
    row = {
        "name": name,
        "dir": path,
        "method": c.summary.get("method"),
        "R": c.radius,
        "thicknesses": [e["thickness"] for e in c.entries],
        "rate_c": [_rate(e, "rate_c") for e in c.entries],
    }
    for key, rate in RATIOS:
        row[key] = [_ratio(e, rate) for e in c.entries]
    row.update({
        "S_top_rate": [_top_rate_s(c, e) for e in c.entries],
        "tau_planar": [_tau(e) for e in c.entries],
        "alpha": [_fit(e.get("alpha")) for e in c.entries],
        "weibull_mu": _weibull(c),
        "spanning_above_threshold": [_spanning(spanning[e["thickness"]])
                                     if e["thickness"] in spanning else None
                                     for e in c.entries],
        "nu_collapse": _fit(c.summary.get("nu_collapse")),
        "nu_direct": _fit(c.summary.get("nu_direct")),
        "has_late_break_column": bool(c.points) and LATE_BREAK_COLUMN in c.points[0],
        "late_break_fraction": _late_breaks(c),
        "wall_time_s": timing.get("wall_time_s"),
        "runs_this_session": timing.get("runs_this_session"),
        "runs": c.summary.get("n_runs_finished"),
        "runs_failed": c.summary.get("n_runs_failed"),
        "claims": verdicts,
        "verdicts": {v: sum(1 for x in verdicts.values() if x == v) for v in VERDICTS},
    })
    return row


def screen(dirs):
    """{"variants": [row per variant]} of the directories (see variants and variant)."""
    if not dirs:
        raise StudyError("no campaign or comparison directory given")
    return {"variants": [variant(name, path) for name, path in variants(dirs)]}


# --- the table ----------------------------------------------------------------------------------


def _list(values, fmt):
    return ", ".join("—" if v is None else fmt(v) for v in values)


def _fmt_ratio(r):
    text = f"{r['value']:.0f}" if r["value"] >= 10.0 else f"{r['value']:.2g}"
    return (">" if r["above_grid"] else "") + text


def _fmt_fit(fit):
    if fit is None:
        return "—"
    error = f" ± {fit['error']:.1g}" if fit["error"] is not None else ""
    return f"{fit['value']:.3f}{error}"


def _fmt_wall(row):
    if row["wall_time_s"] is None:
        return "—"
    text = f"{row['wall_time_s']:.0f}"
    session, runs = row["runs_this_session"], row["runs"]
    if session is not None and runs is not None and session < runs + (row["runs_failed"] or 0):
        text += f" ({session} runs)"  # the last session of a resumed campaign
    return text


def _fmt_runs(row):
    if row["runs"] is None:
        return "—"
    return f"{row['runs']}" + (f" ({row['runs_failed']} failed)" if row["runs_failed"] else "")


def _share(key):
    def fmt(s):
        return "—" if s[key] is None else f"{100.0 * s[key]:.0f}"
    return fmt


#: The columns: header, cell of a row, key (below the table).
COLUMNS = (
    ("variant", lambda r: r["name"], "the campaign's directory name, or the comparison's arm"),
    ("method", lambda r: r["method"] or "—", "the campaign's solver (dem, fem)"),
    ("R", lambda r: f"{r['R']:g}", "ring radius [l0]"),
    ("ΔR/R", lambda r: _list(r["thicknesses"], lambda t: f"{t:g}"),
     "the thicknesses, the order of every per-thickness cell"),
    ("ε̇_c", lambda r: _list(r["rate_c"], lambda x: (">" if x["above_grid"] else "")
                           + reproduction._fmt_rate(x["value"])),
     "breakup threshold (normalised ε̇R/v_e)"),
    ("W = ε̇_sc/ε̇_c", lambda r: _list(r["W"], _fmt_ratio),
     "width of the segmentation range; \">X\": above the grid's highest rate"),
    ("ε̇_f/ε̇_c", lambda r: _list(r["f_over_c"], _fmt_ratio),
     "end of the crossover (no more spanning pieces) over the threshold"),
    ("ε̇_s/ε̇_c", lambda r: _list(r["s_over_c"], _fmt_ratio),
     "shattering rate over the threshold"),
    ("S at top rate", lambda r: _list(r["S_top_rate"], lambda s: f"{s['value']:.2f}"),
     "S = 1 − s, the non-powder mass fraction, at the grid's highest rate"),
    ("τ planar", lambda r: _list(r["tau_planar"], lambda t: f"{t['value']:.2f}"
                                 + ("*" if t["at_bound"] else "")),
     "pooled τ of the non-spanning masses above ε̇_f (the disc: all rates); * at the fit's bound"),
    ("α", lambda r: _list(r["alpha"], lambda a: f"{a['value']:.2f}"),
     "exponent of ⟨m⟩ ∝ ε̇^−α"),
    ("mean μ", lambda r: "—" if r["weibull_mu"]["mean"] is None
     else f"{r['weibull_mu']['mean']:.2f}",
     "mean over the rings of the Weibull shape of the spanning masses (segmentation range, "
     "shapes at ≥ 3 rates)"),
    ("spanning above ε̇_c [%]", lambda r: _list(r["spanning_above_threshold"], _share("share")),
     "number share of spanning fragments at the first rate above ε̇_c where all broke, "
     "powder counted"),
    ("spanning, no powder [%]",
     lambda r: _list(r["spanning_above_threshold"], _share("share_without_powder")),
     "the same share among the fragments of more than one cell"),
    ("ν collapse", lambda r: _fmt_fit(r["nu_collapse"]), "ν of the collapse of S(ε̇·ΔR^ν)"),
    ("ν direct", lambda r: _fmt_fit(r["nu_direct"]), "ν of the direct fit ε̇_s ∝ ΔR^−ν"),
    ("late breaks [%]", lambda r: "—" if r["late_break_fraction"] is None
     else f"{100.0 * r['late_break_fraction']:.2g}",
     "mean over the runs of the share of each run's breaks after 2 R/v_e"),
    ("wall [s]", _fmt_wall, "wall time of the campaign (timing.json; a resumed campaign's last "
     "session, with its runs in brackets)"),
    ("runs", _fmt_runs, "finished runs of the campaign"),
    ("claims r/p/n/u", lambda r: "/".join(str(r["verdicts"][v]) for v in VERDICTS),
     "verdicts of ringfrag.reproduction on the campaign: reproduced / partly / not reproduced "
     "/ undecided"),
)


def markdown(result):
    """The table, one row per variant, then the key of its columns. The late-break column is
    left out when no variant's points.csv has the column."""
    late = any(r["has_late_break_column"] for r in result["variants"])
    columns = [c for c in COLUMNS if late or c[0] != "late breaks [%]"]
    lines = ["| " + " | ".join(c[0] for c in columns) + " |",
             "|" + "---|" * len(columns)]
    for row in result["variants"]:
        lines.append("| " + " | ".join(c[1](row) for c in columns) + " |")
    lines += ["", "Key:", ""]
    lines += [f"- *{c[0]}*: {c[2]}" for c in columns]
    lines += ["", verdict_table(result)]
    return "\n".join(lines) + "\n"


#: The verdicts as the claims table abbreviates them.
_SHORT_VERDICT = {"reproduced": "**yes**", "partly": "partly", "not reproduced": "no",
                  "undecided": "—"}


def verdict_table(result):
    """Claims × variants: the verdict of every claim of ringfrag.reproduction on each variant."""
    names = [r["name"] for r in result["variants"]]
    lines = ["| claim | " + " | ".join(names) + " |", "|" + "---|" * (len(names) + 1)]
    for key, text, _ in reproduction.CLAIMS:
        cells = [_SHORT_VERDICT.get(r["claims"].get(key), "—") for r in result["variants"]]
        lines.append(f"| {text} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None):
    return table_tool_main(argv, "screening",
                           "The model variants screening table of ringfrag campaigns.",
                           "campaign or comparison directories", screen, markdown, StudyError)


if __name__ == "__main__":
    sys.exit(main())
