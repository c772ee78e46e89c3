// SPDX-License-Identifier: GPL-3.0-or-later
// Every parameter a program with these methods reads, assembled here at the top from what each
// layer declares (docs/architecture.md, "Parameters"): the shared mesh, load and run keys
// (common/), each method's own (its Method::declare_parameters), the campaign's (sweep.*), the
// analysis's (analysis.*), the calibration's and the comparison's (compare/). No layer below
// assembles the whole registry, so none depends on the layers beside it for its keys.
#pragma once

#include "ringfrag/common/config.hpp"
#include "ringfrag/common/method.hpp"

namespace ringfrag::app {

/// The registry of every key, each declared once, in a fixed order (the order of
/// `config --defaults` and of a recorded sweep.toml).
ParameterRegistry program_parameters(const MethodRegistry& methods);

}  // namespace ringfrag::app
