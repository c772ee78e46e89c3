// SPDX-License-Identifier: GPL-3.0-or-later
// The figures of a campaign or a comparison, drawn by the project's Python package
// (python/ringfrag/figures.py, matplotlib) from the tables and summary.json already written:
// `python3 -m ringfrag.draw DIR [FIGURE ...]` into DIR/plots/ (PNG and PDF). The one place
// that knows where the package and the interpreter are.
#pragma once

#include <string>
#include <vector>

namespace ringfrag::compare {

/// Where the figures come from: the interpreter and the directory that holds the package.
struct FigureScripts {
  /// $RINGFRAG_PYTHON3, else the interpreter found when the project was configured
  /// (RINGFRAG_PYTHON_EXECUTABLE: Debian's /usr/bin/python3, which has python3-matplotlib).
  std::string interpreter;
  /// $RINGFRAG_PYTHON, else the installed package (share/ringfrag/python beside lib/ringfrag),
  /// else the source tree's python/ directory of the build (a compile definition).
  std::string package_dir;
};
FigureScripts figure_scripts();

/// What drawing the figures gave: drawn, or not and why (one line, to print as it is).
struct FiguresOutcome {
  bool drawn = false;
  /// Empty when drawn; else "ringfrag: figures not drawn: …" — unless the script said it itself
  /// (matplotlib missing), then empty too and `drawn` false.
  std::string message;
  /// The script refused the directory or a figure name (status 2; it has said why).
  bool bad_input = false;
};

/// Runs `interpreter -m ringfrag.draw dir [figures ...]` with the package on PYTHONPATH, its
/// output passed through, and waits for it. Never throws for a missing interpreter or a failing
/// script (the tables are the result; the figures can be drawn later with `ringfrag plot`).
FiguresOutcome draw_figures(const std::string& dir, const std::vector<std::string>& figures = {});

}  // namespace ringfrag::compare
