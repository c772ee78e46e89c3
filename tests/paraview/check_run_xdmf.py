# SPDX-License-Identifier: GPL-3.0-or-later
"""ParaView opens a run's run.xdmf as a user would and colours its last step by fragment type.

pvpython check_run_xdmf.py RUN_DIR PNG
  RUN_DIR: a finished `ringfrag dem` or `ringfrag fem` run (run.xdmf, run.h5, summary.json)
  PNG:     the picture of the last step, coloured by fragment type

No filter is applied: the reader's output is shown and coloured directly. Checks that the last
step's time is the run's end, that `fragment_type` is a cell array whose range lies within the
four types (0 spanning … 3 bulk) and covers the types of summary.json's fragment counts, that
`fragment` and `powder` are there too, that the links carry `intact` with as many zeros as
summary.json's broken links in links.xdmf, and that the step's `t_normalized` field is the end in
R/v_e in both files.
Exits 1 naming the first failed check.
"""
import json
import os
import sys

from paraview import servermanager
from paraview.simple import (ColorBy, GetActiveViewOrCreate, GetAnimationScene, OpenDataFile,
                             Render, ResetCamera, SaveScreenshot, Show, UpdatePipeline)
from paraview.vtk.numpy_interface import dataset_adapter


def fail(message):
    print("FAILED: " + message)
    sys.exit(1)


def open_last_step(path, t_end):
    """The reader of an XDMF file, at its last step, which must be the run's end."""
    reader = OpenDataFile(path)
    if reader is None:
        fail("ParaView cannot open " + path)
    times = list(reader.TimestepValues) if reader.TimestepValues else []
    if len(times) < 2:
        fail("%s has %d time steps" % (path, len(times)))
    if abs(times[-1] - t_end) > 1e-6 * t_end:
        fail("%s: last step at t = %g, the run ended at %g" % (path, times[-1], t_end))
    UpdatePipeline(time=times[-1], proxy=reader)
    return reader, times


def check_normalized_time(reader, summary, path):
    """The step's t_normalized field data is the end of the run in R/v_e."""
    if "t_normalized" not in reader.FieldData.keys():
        fail("%s: no t_normalized field data" % path)
    value = reader.FieldData["t_normalized"].GetRange()[0]
    expected = summary["t_end_normalized"]
    if abs(value - expected) > 1e-6 * expected:
        fail("%s: t_normalized %g, the run ended at %g R/v_e" % (path, value, expected))
    return value


def main(run_dir, png):
    with open(os.path.join(run_dir, "summary.json")) as f:
        summary = json.load(f)
    run_xdmf = os.path.join(run_dir, "run.xdmf")
    reader, times = open_last_step(run_xdmf, summary["t_end"])
    scene = GetAnimationScene()
    scene.UpdateAnimationUsingDataTimeSteps()
    scene.AnimationTime = times[-1]

    # What the colour menu offers: the reader's cell arrays at this time.
    cell_arrays = reader.CellData.keys()
    for name in ("fragment_type", "fragment", "powder"):
        if name not in cell_arrays:
            fail("no cell array %s in the colour menu (has %s)" % (name, cell_arrays))
    lo, hi = reader.CellData["fragment_type"].GetRange()
    counts = summary["fragments"]
    present = [t for t, key in enumerate(("spanning", "inner_surface", "outer_surface", "bulk"))
               if counts[key] > 0]
    if lo < 0 or hi > 3 or lo != min(present) or hi != max(present):
        fail("fragment_type range [%g, %g], the summary has types %s" % (lo, hi, present))
    # One dataset: ParaView's default XDMF reader (Xdmf3) cannot colour the multipiece dataset
    # it makes of a spatial collection by an array only some grids have (a solid colour).
    data = servermanager.Fetch(reader)
    if not data.IsA("vtkDataSet"):
        fail("the last step of run.xdmf is a %s, not one dataset" % data.GetClassName())
    print("run.xdmf: %d steps; fragment_type range [%g, %g] (types present: %s)"
          % (len(times), lo, hi, present))
    t_normalized = check_normalized_time(reader, summary, run_xdmf)
    print("last step: t = %g = %g R/v_e" % (times[-1], t_normalized))

    # The links: as many not intact at the last step as the run's broken links.
    links_xdmf = os.path.join(run_dir, "links.xdmf")
    links, _ = open_last_step(links_xdmf, summary["t_end"])
    if "intact" not in links.CellData.keys():
        fail("links.xdmf: no cell array intact (has %s)" % links.CellData.keys())
    intact = dataset_adapter.WrapDataObject(servermanager.Fetch(links)).CellData["intact"]
    broken = int((intact == 0).sum())
    if broken != summary["n_links_broken"]:
        fail("%d links not intact at the last step, summary.json says %d broken"
             % (broken, summary["n_links_broken"]))
    check_normalized_time(links, summary, links_xdmf)
    print("links.xdmf: %d of %d links broken at the last step" % (broken, intact.shape[0]))

    # The FEM's cohesive points: their damage, between 0 and 1.
    interfaces_xdmf = os.path.join(run_dir, "interfaces.xdmf")
    if summary["method"] == "fem":
        interfaces, _ = open_last_step(interfaces_xdmf, summary["t_end"])
        if "damage" not in interfaces.PointData.keys():
            fail("interfaces.xdmf: no point array damage")
        lo, hi = interfaces.PointData["damage"].GetRange()
        if lo < 0 or hi > 1 or (summary["n_links_broken"] > 0 and hi != 1):
            fail("interfaces.xdmf: damage range [%g, %g]" % (lo, hi))
        print("interfaces.xdmf: damage range [%g, %g]" % (lo, hi))

    view = GetActiveViewOrCreate("RenderView")
    view.ViewSize = [800, 800]
    display = Show(reader, view)
    ColorBy(display, ("CELLS", "fragment_type"))
    display.RescaleTransferFunctionToDataRange(False, True)
    display.SetScalarBarVisibility(view, True)
    ResetCamera(view)
    Render(view)
    SaveScreenshot(png, view, ImageResolution=[800, 800])
    if not os.path.exists(png) or os.path.getsize(png) == 0:
        fail("no picture written to " + png)
    print("%s: last step coloured by fragment_type, picture %s (%d bytes)"
          % (summary["method"], png, os.path.getsize(png)))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        fail("usage: pvpython check_run_xdmf.py RUN_DIR PNG")
    main(sys.argv[1], sys.argv[2])
