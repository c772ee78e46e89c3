# SPDX-License-Identifier: GPL-3.0-or-later
"""A run's snapshots in ParaView, coloured by fragment type as fragments.png is, time in R/v_e.

    pvpython paraview_view.py RUN_DIR [--time normalized|physical] [--screenshot FILE]
                                      [--state FILE] [--no-links]

RUN_DIR is a finished ``ringfrag dem``, ``fem`` or ``run`` (run.xdmf, links.xdmf, summary.json).
The script opens run.xdmf and links.xdmf and sets up:

* ``fragment_category`` (a Calculator on the cells): the final fragment type of every cell, or 4
  where the cell's fragment is powder (a single cell), coloured by a categorical colour map whose
  annotations are the names and colours of the fragments.png legend, in its order: spanning
  (blue), bulk (green), inner surface (orange), outer surface (vermilion), powder (single cells)
  (dark grey). ``fragment_type`` itself gets the four type names and colours too, for when it is
  picked in the colour menu;
* time: with ``--time normalized`` (the default) the steps are in R/v_e, by a TemporalShiftScale
  (Scale = 1/(R/v_e), R/v_e = summary.json's t_end / t_end_normalized in the solver's unit t) in
  front of each reader, whose own raw times are then kept off the animation; ``--time physical``
  keeps the solver's t. A text in the view's corner gives the time and its unit;
* the links (links.xdmf) as lines, hidden: their eye in the Pipeline Browser shows them
  (colour them by ``intact``, the FEM's also by ``damage``);
* the view at the last step (the final state), in 2-D.

``--screenshot FILE`` writes a PNG of that view and ``--state FILE`` a ParaView state (.pvsm, to
be opened by ``paraview --state=FILE``); with neither, pvpython opens an interactive window.
Off-screen, run pvpython under ``xvfb-run -a``. In the ParaView GUI's Python shell:

    exec(open("PATH/paraview_view.py").read()); show_run("RUN_DIR")

Needs ParaView's Python (Debian: paraview, python3-paraview); nothing else of ringfrag. This
module is not imported by the ringfrag package (paraview.simple is imported inside show_run).
"""

import argparse
import json
import os
import re
import sys

# The fragments.png legend (common/src/run_output.cpp draw_fragments_png, type_colour and
# kPowderColour; the figures' TYPE_COLORS in figures.py): in its order, the value of
# fragment_category, the label, the colour. The values 0-3 are the codes of fragment_type
# (fragments.hpp FragmentType, reader.py FRAGMENT_TYPES); 4 is powder, which the picture shows
# grey whatever the type of the single cell.
LEGEND = (
    (0, "spanning", "#0072B2"),
    (3, "bulk", "#009E73"),
    (1, "inner surface", "#E69F00"),
    (2, "outer surface", "#D55E00"),
    (4, "powder (single cells)", "#555555"),
)
POWDER = 4
CATEGORY_ARRAY = "fragment_category"
TIME_MODES = ("normalized", "physical")


def rgb(colour):
    """"#RRGGBB" as three floats in [0, 1]."""
    return [int(colour[i:i + 2], 16) / 255.0 for i in (1, 3, 5)]


def time_unit(run_dir):
    """R/v_e in the solver's time unit t: summary.json's t_end / t_end_normalized, else (no
    summary, or a run that ended at 0) the value run.xdmf's Information time_unit gives."""
    try:
        with open(os.path.join(run_dir, "summary.json")) as f:
            summary = json.load(f)
        if summary.get("t_end_normalized", 0) > 0:
            return summary["t_end"] / summary["t_end_normalized"]
    except (OSError, ValueError, KeyError):
        pass
    with open(os.path.join(run_dir, "run.xdmf")) as f:
        match = re.search(r'Name="time_unit" Value="[^"]*R/v_e = ([0-9.eE+-]+) t"', f.read())
    if not match:
        raise ValueError("%s: neither summary.json nor run.xdmf give R/v_e" % run_dir)
    return float(match.group(1))


def _categorical(lut, entries):
    """Makes `lut` a categorical colour map of `entries` (value, label, colour), in that order."""
    lut.InterpretValuesAsCategories = 1
    lut.AnnotationsInitialized = 1
    annotations, colours = [], []
    for value, label, colour in entries:
        annotations += [str(value), label]
        colours += rgb(colour)
    lut.Annotations = annotations
    lut.IndexedColors = colours


def _open(simple, path, unit, mode, name):
    """The reader of an XDMF file and what the view shows of it: in R/v_e, through a
    TemporalShiftScale whose reader's own times are kept off the animation, or as read."""
    reader = simple.OpenDataFile(path)
    if reader is None:
        raise RuntimeError("ParaView cannot open " + path)
    simple.RenameSource(name + " (t)", reader)
    if mode == "physical":
        return reader, reader
    shifted = simple.TemporalShiftScale(Input=reader)
    shifted.PreShift = 0.0
    shifted.PostShift = 0.0
    shifted.Scale = 1.0 / unit
    simple.RenameSource(name + " (R/v_e)", shifted)
    keeper = simple.GetTimeKeeper()
    keeper.SuppressedTimeSources = list(keeper.SuppressedTimeSources) + [reader]
    return reader, shifted


def show_run(run_dir, time="normalized", links=True, view=None):
    """Sets the run up in `view` (the active render view by default), at its last step.

    Returns a dict of the proxies made: reader, source (what the time is read from: the shift
    or the reader), categories (the Calculator), display, lut, annotation, links (or None),
    view, time_unit (R/v_e in t) and times (the animation's steps, in the chosen unit)."""
    from paraview import simple  # noqa: PLC0415 (pvpython only; the package does not need it)

    if time not in TIME_MODES:
        raise ValueError("time is %r, not one of %s" % (time, ", ".join(TIME_MODES)))
    run_dir = os.path.abspath(run_dir)
    unit = time_unit(run_dir)
    if view is None:
        view = simple.GetActiveViewOrCreate("RenderView")

    reader, source = _open(simple, os.path.join(run_dir, "run.xdmf"), unit, time, "run.xdmf")
    categories = simple.Calculator(Input=source)
    categories.AttributeType = "Cell Data"
    categories.ResultArrayName = CATEGORY_ARRAY
    categories.Function = "powder*%d + (1-powder)*fragment_type" % POWDER
    categories.ResultArrayType = "Int"
    simple.RenameSource("fragment types", categories)
    display = simple.Show(categories, view)
    simple.ColorBy(display, ("CELLS", CATEGORY_ARRAY))
    display.Ambient = 1.0  # unlit: the colours of the legend, as in fragments.png
    display.Diffuse = 0.0
    lut = simple.GetColorTransferFunction(CATEGORY_ARRAY)
    _categorical(lut, LEGEND)
    display.SetScalarBarVisibility(view, True)
    bar = simple.GetScalarBar(lut, view)
    bar.Title = "fragment type"
    bar.ComponentTitle = ""
    # fragment_type picked in the colour menu: the four types, without powder.
    _categorical(simple.GetColorTransferFunction("fragment_type"),
                 [entry for entry in LEGEND if entry[0] != POWDER])

    links_source = None
    if links and os.path.exists(os.path.join(run_dir, "links.xdmf")):
        _, links_source = _open(simple, os.path.join(run_dir, "links.xdmf"), unit, time,
                                "links.xdmf")
        links_display = simple.Show(links_source, view)
        simple.ColorBy(links_display, ("CELLS", "intact"))
        simple.Hide(links_source, view)

    if time == "normalized":
        text = "t = {time:.4g} R/v_e"
    else:
        text = "t = {time:.4g} t  (R/v_e = %.6g t)" % unit
    annotation = simple.AnnotateTimeFilter(Input=source)
    annotation.Format = text
    simple.RenameSource("time", annotation)
    annotation_display = simple.Show(annotation, view)
    annotation_display.WindowLocation = "Upper Left Corner"
    annotation_display.FontSize = 18

    scene = simple.GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    times = list(simple.GetTimeKeeper().TimestepValues)
    if times:
        scene.AnimationTime = times[-1]
    view.InteractionMode = "2D"
    simple.SetActiveSource(categories)
    simple.ResetCamera(view)
    simple.Render(view)
    return {"reader": reader, "source": source, "categories": categories, "display": display,
            "lut": lut, "annotation": annotation, "links": links_source, "view": view,
            "time_unit": unit, "times": times}


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="pvpython paraview_view.py",
        description="A ringfrag run in ParaView: cells coloured by fragment type as in "
                    "fragments.png, time in R/v_e (or t).")
    parser.add_argument("run_dir", help="the directory of a finished ringfrag run")
    parser.add_argument("--time", choices=TIME_MODES, default="normalized",
                        help="the animation's time: R/v_e (normalized, default) or the "
                             "solver's t (physical)")
    parser.add_argument("--screenshot", metavar="FILE", help="write a PNG of the last step")
    parser.add_argument("--state", metavar="FILE", help="write a ParaView state (.pvsm)")
    parser.add_argument("--size", type=int, nargs=2, default=(1000, 1000),
                        metavar=("WIDTH", "HEIGHT"), help="the view's size in pixels")
    parser.add_argument("--no-links", action="store_true", help="do not open links.xdmf")
    args = parser.parse_args(argv)
    from paraview import simple  # noqa: PLC0415

    view = simple.GetActiveViewOrCreate("RenderView")
    view.ViewSize = list(args.size)
    shown = show_run(args.run_dir, time=args.time, links=not args.no_links, view=view)
    times = shown["times"]
    print("%s: %d steps, t = %g … %g %s (R/v_e = %.9g t); coloured by %s"
          % (args.run_dir, len(times), times[0] if times else 0, times[-1] if times else 0,
             "R/v_e" if args.time == "normalized" else "t", shown["time_unit"], CATEGORY_ARRAY))
    if args.state:
        simple.SaveState(args.state)
        print("state: " + args.state)
    if args.screenshot:
        simple.SaveScreenshot(args.screenshot, view, ImageResolution=list(args.size))
        print("screenshot: " + args.screenshot)
    if not args.state and not args.screenshot:
        simple.Interact(view)
    return 0


if __name__ == "__main__":
    # pvpython names the script in sys.argv[0]; the GUI's Python shell (exec, or its Run
    # Script) does not: there the script only defines show_run.
    if sys.argv and sys.argv[0].endswith(".py"):
        try:
            status = main()
        except SystemExit as exit:  # argparse's usage errors, --help
            status = exit.code
        # pvpython crashes (SIGSEGV) when sys.exit is called: leave it by os._exit then.
        if status:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(status if isinstance(status, int) else 1)
    else:
        print("ringfrag paraview_view: call show_run(RUN_DIR) (time='normalized' or 'physical')")
