# SPDX-License-Identifier: GPL-3.0-or-later
"""What python/ringfrag/paraview_view.py sets up in ParaView, checked against the run's files.

pvpython check_paraview_view.py SCRIPT RUN_DIR normalized|physical
pvpython check_paraview_view.py SCRIPT RUN_DIR state PVSM
  SCRIPT:  paraview_view.py
  RUN_DIR: a finished `ringfrag dem` or `ringfrag fem` run
  normalized, physical: calls the script's show_run(RUN_DIR, time=...);
  state PVSM: loads the state the script wrote (--state, time normalized) instead.

Checks that the cells are coloured by `fragment_category` through a categorical colour map whose
annotations are the fragments.png legend, in its order and colours (read from the legend's
swatches in RUN_DIR/fragments.png) with the names it prints; that `fragment_type` has the four
type names; that `fragment_category` is the cell's type, or 4 where it is powder; that the
animation's steps are run.xdmf's times divided by R/v_e = summary.json's t_end /
t_end_normalized (and each step's t_normalized field), or the times themselves (physical), with
the raw reader's times kept off the animation; and that the time annotation names the unit.
Exits 1 naming the first failed check.
"""
import importlib.util
import json
import os
import sys

from paraview import servermanager, simple
from paraview.vtk.numpy_interface import dataset_adapter
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOImage import vtkPNGReader

# The labels of the fragments.png legend (common/src/run_output.cpp draw_fragments_png), top to
# bottom, with the fragment_type code each stands for (None: powder, the grey single cells).
PNG_LEGEND = (("spanning", 0), ("bulk", 3), ("inner surface", 1), ("outer surface", 2),
              ("powder (single cells)", None))
TYPE_NAMES = ("spanning", "inner_surface", "outer_surface", "bulk")  # reader.py FRAGMENT_TYPES


def fail(message):
    print("FAILED: " + message)
    sys.stdout.flush()
    os._exit(1)  # not sys.exit: pvpython crashes on it


def png_legend_colours(path):
    """The colours of the legend's swatches in fragments.png, top to bottom (0-255 RGB).

    The swatches are 14-pixel squares at x = 20…34 below the title (common/src/picture.cpp): the
    column x = 27 from the title's bottom (y = 40) to y = 200, runs of one colour that is not the
    white background."""
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    width, height, _ = image.GetDimensions()
    pixels = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(height, width, -1)
    column = pixels[::-1, 27, :3]  # VTK's rows run bottom to top
    colours, previous = [], None
    for y in range(40, min(200, height)):
        colour = tuple(int(c) for c in column[y])
        if colour != (255, 255, 255) and colour != previous:
            colours.append(colour)
        previous = colour
    return colours


def check_lut(lut, entries, what):
    """`lut` is categorical with `entries` ((value or None, label, (r, g, b)), in order)."""
    if not lut.InterpretValuesAsCategories:
        fail("%s: the colour map is not categorical" % what)
    annotations = list(lut.Annotations)
    labels = annotations[1::2]
    expected = [label for _, label, _ in entries]
    if labels != expected:
        fail("%s: annotations %s, fragments.png's legend %s" % (what, labels, expected))
    colours = list(lut.IndexedColors)
    got = [tuple(int(round(255 * c)) for c in colours[3 * i:3 * i + 3])
           for i in range(len(colours) // 3)]
    want = [colour for _, _, colour in entries]
    if got != want:
        fail("%s: colours %s, fragments.png's legend %s" % (what, got, want))
    for (value, label, _), annotated in zip(entries, annotations[0::2]):
        if value is not None and annotated != str(value):
            fail("%s: %s annotates the value %s, its fragment_type is %d"
                 % (what, label, annotated, value))
    return dict(zip(labels, annotations[0::2]))


def check_times(raw_times, times, unit, mode, reader):
    """The animation's steps are the reader's times in R/v_e (or as read) and agree with every
    step's own t_normalized."""
    expected = [t / unit for t in raw_times] if mode == "normalized" else list(raw_times)
    if len(times) != len(expected) or any(abs(a - b) > 1e-9 * max(1.0, abs(b))
                                          for a, b in zip(times, expected)):
        fail("animation steps %s, expected run.xdmf's times %s %s"
             % (times, raw_times, "/ %.9g" % unit if mode == "normalized" else "as read"))
    for t, shown in zip(raw_times, times):
        reader.UpdatePipeline(t)
        field = reader.FieldData["t_normalized"].GetRange()[0]
        normalized = shown if mode == "normalized" else shown / unit
        if abs(normalized - field) > 1e-6 * max(1.0, field):
            fail("the step at t = %g is %g R/v_e, its t_normalized field %g"
                 % (t, normalized, field))


def check_h5_times(run_dir, times, mode):
    """The animation's steps are run.h5's snapshot times (the attributes t_normalized or time of
    /snapshots/NNNN), where Debian's python3-h5py is there to read them; else says so."""
    try:
        import h5py  # noqa: PLC0415 (optional here)
    except ImportError:
        return "run.h5 not read (no h5py)"
    key = "t_normalized" if mode == "normalized" else "time"
    with h5py.File(os.path.join(run_dir, "run.h5"), "r") as f:
        snapshots = f["snapshots"]
        expected = [float(snapshots[name].attrs[key]) for name in sorted(snapshots)]
    if len(times) != len(expected) or any(abs(a - b) > 1e-8 * max(1.0, abs(b))
                                          for a, b in zip(times, expected)):
        fail("animation steps %s, run.h5's snapshots' %s %s" % (times, key, expected))
    return "= run.h5's /snapshots/*/%s" % key


def main(script, run_dir, mode, state=None):
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    unit = summary["t_end"] / summary["t_end_normalized"]
    if state is None:
        spec = importlib.util.spec_from_file_location("paraview_view", script)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        shown = module.show_run(run_dir, time=mode)
        if abs(shown["time_unit"] - unit) > 1e-12 * unit:
            fail("R/v_e %g, summary.json gives %g" % (shown["time_unit"], unit))
    else:
        simple.LoadState(state)
        mode = "normalized"
    reader = simple.FindSource("run.xdmf (t)")
    categories = simple.FindSource("fragment types")
    annotation = simple.FindSource("time")
    if reader is None or categories is None or annotation is None:
        fail("the pipeline lacks run.xdmf (t), fragment types or time: %s"
             % list(simple.GetSources().keys()))
    view = simple.GetActiveViewOrCreate("RenderView")

    # The colours: fragments.png's legend, in its order.
    png = os.path.join(run_dir, "fragments.png")
    legend = png_legend_colours(png)
    if len(legend) != len(PNG_LEGEND):
        fail("%s: %d legend swatches %s, expected %d" % (png, len(legend), legend, len(PNG_LEGEND)))
    entries = [(code, label, colour) for (label, code), colour in zip(PNG_LEGEND, legend)]
    display = simple.GetDisplayProperties(categories, view)
    if list(display.ColorArrayName) != ["CELLS", "fragment_category"]:
        fail("the cells are coloured by %s" % list(display.ColorArrayName))
    lut = simple.GetColorTransferFunction("fragment_category")
    values = check_lut(lut, entries, "fragment_category")
    check_lut(simple.GetColorTransferFunction("fragment_type"),
              [entry for entry in entries if entry[0] is not None], "fragment_type")

    # Each cell's category at the last step: its type, or powder's value where its fragment is
    # one cell. Before the times are checked: ParaView 5.11's XDMF reader (Xdmf3ReaderS) hands
    # out arrays that stop holding their values once it has read another step, and a filter's
    # output kept from before (the Calculator's fragment_type, powder passed through) with them;
    # the Calculator's own fragment_category stays right.
    keeper = simple.GetTimeKeeper()
    categories.UpdatePipeline(keeper.Time)
    cells = dataset_adapter.WrapDataObject(servermanager.Fetch(categories)).CellData
    category = cells["fragment_category"]
    powder_value = int(values["powder (single cells)"])
    expected = cells["fragment_type"] * (1 - cells["powder"]) + powder_value * cells["powder"]
    if (category != expected).any():
        fail("fragment_category is not fragment_type with powder as %d" % powder_value)
    shown = {label: int((category == int(values[label])).sum()) for label in values}

    # The times, and the view at the last step.
    raw_times = list(reader.TimestepValues)
    times = list(keeper.TimestepValues)
    check_times(raw_times, times, unit, mode, reader)
    h5 = check_h5_times(run_dir, times, mode)
    if abs(keeper.Time - times[-1]) > 1e-12 * max(1.0, times[-1]):
        fail("the view is at %g, the last step is %g" % (keeper.Time, times[-1]))
    annotation.UpdatePipeline(times[-1])
    text = servermanager.Fetch(annotation).GetColumn(0).GetValue(0)
    unit_text = "R/v_e" if mode == "normalized" else " t  (R/v_e"
    if unit_text not in text or ("%.4g" % times[-1]) not in text:
        fail("the time annotation reads %r at %g" % (text, times[-1]))

    print("%s %s: fragment_category annotated %s in fragments.png's order and colours; cells %s;"
          % (summary["method"], mode if state is None else "state " + os.path.basename(state),
             ", ".join("%s %s" % (values[label], label) for label in values), shown))
    print("  steps %s (%s, %s; run.xdmf: %s); annotation %r"
          % (", ".join("%.6g" % t for t in times),
             "R/v_e = %.9g t" % unit if mode == "normalized" else "t", h5,
             ", ".join("%.6g" % t for t in raw_times), text))


if __name__ == "__main__":
    if len(sys.argv) not in (4, 5) or sys.argv[3] not in ("normalized", "physical", "state") \
            or (sys.argv[3] == "state") != (len(sys.argv) == 5):
        fail("usage: pvpython check_paraview_view.py SCRIPT RUN_DIR normalized|physical|state"
             " [PVSM]")
    main(sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4] if len(sys.argv) == 5 else None)
