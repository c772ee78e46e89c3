# SPDX-License-Identifier: GPL-3.0-or-later
"""Draws the figures of a campaign (:mod:`ringfrag.figures`) or of a comparison
(:mod:`ringfrag.comparison_figures`) into DIR/plots/: the entry point that ``ringfrag analyze``,
``ringfrag plot``, the end of a sweep and ``ringfrag compare`` run, and the one writer of figure
files (each to a temporary name, renamed when complete).

Usage::

    python3 -m ringfrag.draw DIR [FIGURE ...] [--format png,pdf]

Exit status: 0 drawn (some perhaps skipped), 1 a figure could not be written, 2 a bad directory
or figure name, 3 matplotlib or numpy is not installed (the line printed says so).
"""

import argparse
import importlib
import os
import signal
import sys

try:
    from ringfrag import comparison_figures
    from ringfrag import figures as campaign_figures
    from ringfrag.files import write_atomically
    from ringfrag.reader import read_campaign
except ImportError as missing:  # python3-numpy comes with python3-matplotlib: say which is missing
    if __name__ == "__main__":
        print(f"ringfrag: figures not drawn: {missing.name or missing} is not installed (the "
              "tables are written; install python3-matplotlib and run `ringfrag plot DIR`)",
              file=sys.stderr)
        sys.exit(3)
    raise


# --- writing ------------------------------------------------------------------------------------


def save_figure(fig, directory, name, formats):
    """Writes fig as directory/name.<format> for each format, each through a temporary file
    renamed when complete (no half-written figure under its final name). Returns the paths."""
    os.makedirs(directory, exist_ok=True)
    paths = []
    for fmt in formats:
        path = os.path.join(directory, f"{name}.{fmt}")
        # No creation date in a PDF: the same data give the same file.
        metadata = {"CreationDate": None} if fmt == "pdf" else None
        write_atomically(path, lambda f, fmt=fmt, metadata=metadata: fig.savefig(
            f, format=fmt, metadata=metadata), binary=True)
        paths.append(path)
    return paths


def _is_comparison(directory):
    marker = os.path.join(directory, ".ringfrag")
    if os.path.isfile(marker):
        with open(marker, encoding="utf-8") as f:
            return f.read().strip() == "comparison"
    return os.path.isfile(os.path.join(directory, "comparison.json"))


def draw_all(directory, names=None, formats=("png", "pdf"), out=sys.stdout):
    """Draws the figures `names` (all when None) of a campaign or comparison directory into
    directory/plots/. Returns ({name: paths} drawn, {name: reason} skipped). Raises ValueError
    for an unknown figure name, and what the readers raise for a bad directory."""
    if _is_comparison(directory):
        figures = comparison_figures.COMPARISON_FIGURES
        source = comparison_figures.read_comparison(directory)
    else:
        figures, source = campaign_figures.CAMPAIGN_FIGURES, read_campaign(directory)
    names = list(figures) if not names else names
    unknown = [n for n in names if n not in figures]
    if unknown:
        raise ValueError(f"unknown figure {unknown[0]} (known: {', '.join(figures)})")
    plt = campaign_figures._plt()
    drawn, skipped = {}, {}
    for name in names:
        try:
            fig = figures[name](source)
        except campaign_figures.MissingData as why:
            skipped[name] = str(why)
            print(f"ringfrag: figure {name} not drawn: {why}", file=out)
            continue
        drawn[name] = save_figure(fig, os.path.join(directory, "plots"), name, formats)
        plt.close(fig)
    return drawn, skipped


def _stop(_signum, _frame):
    raise SystemExit(130)


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m ringfrag.draw",
        description="Draw the figures of a ringfrag campaign or comparison into DIR/plots/.",
    )
    parser.add_argument("dir", help="campaign directory (ringfrag sweep/analyze) or comparison")
    parser.add_argument("figures", nargs="*", help="figures to draw (default: all)")
    parser.add_argument("--format", default="png,pdf", help="comma-separated formats (png,pdf)")
    args = parser.parse_args(argv)
    # SIGTERM (forwarded by ringfrag when it is stopped) ends the script as Ctrl-C does: through
    # the writers' cleanup (files.write_atomically removes its temporary), with status 130.
    signal.signal(signal.SIGTERM, _stop)
    try:
        importlib.import_module("matplotlib")
    except ImportError:
        print("ringfrag: figures not drawn: python3-matplotlib is not installed "
              f"(the tables are written; install it and run `ringfrag plot {args.dir}`)",
              file=sys.stderr)
        return 3
    formats = [f.strip() for f in args.format.split(",") if f.strip()]
    try:
        drawn, _ = draw_all(args.dir, args.figures, formats)
    except (ValueError, FileNotFoundError) as error:
        print(f"ringfrag: error: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        # An error raised inside a library (matplotlib's writers) may name no file: the
        # directory being written is then the one to name.
        where = error.filename or os.path.join(args.dir, "plots")
        why = error.strerror or str(error)
        print(f"ringfrag: failed: cannot write {where}: {why}", file=sys.stderr)
        return 1
    print(f"ringfrag: {len(drawn)} figure(s) written to {os.path.join(args.dir, 'plots')} "
          f"({', '.join(formats)})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
