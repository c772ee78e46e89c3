// SPDX-License-Identifier: GPL-3.0-or-later
// The methods this program offers: one registration line each (common/method.hpp). A new method
// or a variant is one new file in its solver's folder plus one line here.
#include "app.hpp"
#include "ringfrag/dem/dem_method.hpp"
#ifdef RINGFRAG_HAVE_FEM
#include "ringfrag/fem/fem_method.hpp"
#endif

namespace ringfrag::app {

const MethodRegistry& methods() {
  static const MethodRegistry all = [] {
    MethodRegistry r;
    r.add(dem::dem_method());
#ifdef RINGFRAG_HAVE_FEM
    r.add(fem::fem_method());
#endif
    return r;
  }();
  return all;
}

}  // namespace ringfrag::app
