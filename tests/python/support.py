# SPDX-License-Identifier: GPL-3.0-or-later
"""What the Python tests share: a small run and a small campaign made once per test process by
the ringfrag executable ($RINGFRAG_BINARY, set by ctest), in a temporary directory."""

import atexit
import importlib
import os
import shutil
import subprocess
import tempfile

_SCRATCH = None
_MADE = {}

#: The campaign: 2 thicknesses × 3 rates × 2 realisations of an R = 8 ring (12 runs, a few s).
THICKNESSES = [0.2, 0.5]
RATES = [0.002, 0.05, 1.0]
REALIZATIONS = 2


def binary():
    path = os.environ.get("RINGFRAG_BINARY")
    if not path or not os.path.isfile(path):
        raise RuntimeError("RINGFRAG_BINARY must name the ringfrag executable (ctest sets it)")
    return path


def scratch():
    global _SCRATCH
    if _SCRATCH is None:
        _SCRATCH = tempfile.mkdtemp(prefix="ringfrag-python-tests-")
        atexit.register(shutil.rmtree, _SCRATCH, ignore_errors=True)
    return _SCRATCH


def ringfrag(*args, env=None):
    """Runs ringfrag with args; returns the CompletedProcess (output captured)."""
    environment = dict(os.environ, OMP_NUM_THREADS="1", **(env or {}))
    environment.setdefault("RINGFRAG_CACHE_DIR", os.path.join(scratch(), "cache"))
    return subprocess.run([binary(), *args], capture_output=True, text=True, env=environment,
                          check=False, timeout=600)


def _made(name, args):
    if name not in _MADE:
        out = os.path.join(scratch(), name)
        result = ringfrag(*args, "--out", out)
        if result.returncode != 0:
            raise RuntimeError(f"ringfrag {' '.join(args)} failed:\n{result.stderr}")
        _MADE[name] = (out, result)
    return _MADE[name]


def run_dir():
    """A DEM run of an R = 10 ring (about 100 cells)."""
    return _made("run", ["dem", "--set", "ring.R=10", "--set", "load.strain_rate=0.05"])[0]


def _knows(key):
    """Whether this ringfrag declares the parameter `key` (ringfrag config --defaults)."""
    return key in ringfrag("config", "--defaults").stdout


def campaign():
    """(directory, the sweep's CompletedProcess) of the small campaign; it keeps the final states
    of the lowest and highest rate where the build has sweep.keep_states."""
    keep = (["--set", f"sweep.keep_states=[{RATES[0]},{RATES[-1]}]"]
            if _knows("keep_states") else [])
    return _made(
        "campaign",
        [
            "sweep",
            "--set", "ring.R=8",
            "--set", f"sweep.thicknesses=[{','.join(map(str, THICKNESSES))}]",
            "--set", f"sweep.strain_rates=[{','.join(map(str, RATES))}]",
            "--set", f"sweep.realizations={REALIZATIONS}",
            "--set", "sweep.workers=1",
            *keep,
        ],
    )


def comparison():
    """(directory, CompletedProcess) of a comparison of two DEM arms (one with a ten times higher
    strain threshold) on a 1 × 4 × 2 grid; `compare` exits 3 there (the arms disagree)."""
    if "comparison" not in _MADE:
        out = os.path.join(scratch(), "comparison")
        result = ringfrag(
            "compare",
            "--set", "ring.R=8",
            "--set", "sweep.thicknesses=[0.3]",
            "--set", "sweep.strain_rates=[0.001,0.01,0.1,1]",
            "--set", "sweep.realizations=2",
            "--set", "run.t_max=4",
            "--set", "sweep.workers=1",
            "--set", "compare.arms.dem.method=dem",
            "--set", "compare.arms.strong.method=dem",
            "--set", "compare.arms.strong.set.beam.eps_th=0.03",
            "--out", out,
        )
        if result.returncode not in (0, 3):
            raise RuntimeError(f"ringfrag compare failed:\n{result.stderr}")
        _MADE["comparison"] = (out, result)
    return _MADE["comparison"]


def matplotlib_missing():
    """The reason to skip the figure tests, or None when matplotlib can be imported."""
    try:
        importlib.import_module("matplotlib")
    except ImportError:
        return "python3-matplotlib is not installed: the figures are not tested"
    return None
