#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# The installed tree stands on its own (README "Install"): `cmake --install` of the build into a
# fresh prefix, then from there --version, a DEM run, a FEM run (with the FEM), a small campaign
# whose figures are drawn by the installed Python package (a sitecustomize.py beside it leaves a
# mark when the figure script starts from there), and nothing installed with a RUNPATH into the
# build tree; the in-process module (ringfrag._native) runs a DEM run from the installed package.
# The Python package installs on its own with pip (offline, Debian's setuptools).
#   test_install.sh BUILD_DIR SOURCE_DIR WITH_FEM(0|1) PYTHON
set -euo pipefail
build=$1 source=$2 with_fem=$3 python=$4
prefix=$(mktemp -d /tmp/ringfrag_install.XXXXXX)
trap 'rm -rf "$prefix"' EXIT
fail() { echo "test_install: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >/dev/null
bin=$prefix/bin/ringfrag
[[ -x $bin ]] || fail "no bin/ringfrag"
"$bin" --version | grep -q '^ringfrag ' || fail "--version"

for f in "$bin" "$prefix"/libexec/ringfrag/ringfrag-program "$prefix"/lib/ringfrag/*.so; do
  if readelf -d "$f" | grep -E 'R(UN)?PATH' | grep -q "$build"; then
    fail "$f has a RUNPATH into the build tree: $(readelf -d "$f" | grep -E 'R(UN)?PATH')"
  fi
done
[[ -f $prefix/lib/ringfrag/libringfrag-common.so ]] || fail "no lib/ringfrag/libringfrag-common.so"

export RINGFRAG_CACHE_DIR=$prefix/cache OMP_NUM_THREADS=1
"$bin" dem --set ring.R=8 --set ring.thickness=0.3 --set run.t_max=1 --out "$prefix/out/dem" \
  >/dev/null 2>&1 || fail "dem run"
[[ -f $prefix/out/dem/summary.json ]] || fail "dem run wrote no summary.json"
if [[ $with_fem == 1 ]]; then
  [[ -f $prefix/lib/ringfrag/libringfrag-fem.so ]] || fail "no FEM plugin installed"
  "$bin" fem --set ring.R=10 --set ring.thickness=0.2 --set run.t_max=0.5 --out "$prefix/out/fem" \
    >/dev/null 2>&1 || fail "fem run (the plugin from lib/ringfrag)"
  [[ -f $prefix/out/fem/summary.json ]] || fail "fem run wrote no summary.json"
fi

package=$prefix/share/ringfrag/python
[[ -f $package/ringfrag/draw.py ]] || fail "no share/ringfrag/python/ringfrag/draw.py"
mark=$prefix/figures_from_installed_package
printf 'open("%s", "w").close()\n' "$mark" >"$package/sitecustomize.py"
unset RINGFRAG_PYTHON
"$bin" sweep --set ring.R=8 --set 'sweep.thicknesses=[0.3]' --set 'sweep.strain_rates=[0.01,0.1]' \
  --set sweep.realizations=1 --set run.t_max=1 --out "$prefix/out/sweep" >/dev/null 2>&1 ||
  fail "sweep"
[[ -f $mark ]] || fail "the figures were not drawn by the installed package"
ls "$prefix"/out/sweep/plots/*.png >/dev/null 2>&1 || fail "no figures in the sweep's plots/"
# Debian's python3 finds the installed package through the .pth in the prefix's dist-packages.
[[ $(cat "$prefix/lib/python3/dist-packages/ringfrag.pth") == "$package" ]] ||
  fail "lib/python3/dist-packages/ringfrag.pth does not name $package"
# The in-process module from the installed package, outside the source and build trees: a DEM
# run in Python that finds its libraries through the module's RUNPATH.
if compgen -G "$build/python/ringfrag/_native*.so" >/dev/null; then
  (cd "$prefix" && PYTHONPATH=$package "$python" -c '
import ringfrag, ringfrag._native as n
assert "/share/ringfrag/python/" in n.__file__, n.__file__
r = ringfrag.run({"ring": {"R": 10}, "run": {"t_max": 1.0}}, progress=False)
assert r.summary["n_cells"] > 0 and r.dir is None
') || fail "the installed in-process module (ringfrag.run)"
  if readelf -d "$package"/ringfrag/_native*.so | grep -E 'R(UN)?PATH' | grep -q "$build"; then
    fail "the installed _native has a RUNPATH into the build tree"
  fi
fi
[[ -d $prefix/share/ringfrag/examples && -f $prefix/share/doc/ringfrag/README.md ]] ||
  fail "examples or docs not installed"

# The package alone, with pip: a copy of python/, so that the build leaves nothing in the tree.
cp -r "$source/python" "$prefix/python-src"
"$python" -m pip install --quiet --no-build-isolation --no-deps --no-index \
  --target "$prefix/site" "$prefix/python-src" >/dev/null 2>&1 || fail "pip install ./python"
(cd "$prefix" && PYTHONPATH=$prefix/site "$python" -c 'import ringfrag.reader, ringfrag.figures') ||
  fail "the pip-installed package does not import"
[[ -f $prefix/site/ringfrag/ringfrag.mplstyle ]] || fail "the style file is not in the package"
echo "test_install: ok ($prefix)"
