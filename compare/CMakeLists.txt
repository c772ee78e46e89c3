# SPDX-License-Identifier: GPL-3.0-or-later
add_library(ringfrag_compare
  src/sweep_plan.cpp
  src/sweep.cpp
  src/journal.cpp
  src/store.cpp
  src/sweep_mpi.cpp
  src/refinement.cpp
  src/analysis.cpp
  src/analysis_output.cpp
  src/run_statistics.cpp
  src/figures.cpp
  src/calibration.cpp
  src/comparison.cpp
  src/comparison_output.cpp
  src/attribution.cpp
  src/arm_table.cpp
  src/arms.cpp
  src/comparison_parameters.cpp
  src/verdicts.cpp
  src/pictures.cpp
)
target_include_directories(ringfrag_compare PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The campaign layer knows methods only through common/method.hpp: no solver is linked here.
# OpenMP: the sweep sets one OpenMP thread per run (omp_set_num_threads).
target_link_libraries(ringfrag_compare PUBLIC ringfrag_common PRIVATE ringfrag_warnings
  OpenMP::OpenMP_CXX)
# Position-independent: the Python module (app/) links it too.
set_target_properties(ringfrag_compare PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(ringfrag_compare PRIVATE -fno-semantic-interposition)
# The figure scripts (compare/figures.hpp): the source tree's python/ package and the interpreter.
file(RELATIVE_PATH RINGFRAG_PYTHON_FROM_LIBDIR ${CMAKE_INSTALL_PREFIX}/${RINGFRAG_INSTALL_LIBDIR}
  ${CMAKE_INSTALL_PREFIX}/${RINGFRAG_INSTALL_DATADIR}/python)
target_compile_definitions(ringfrag_compare PRIVATE
  RINGFRAG_PYTHON_FROM_LIBDIR="${RINGFRAG_PYTHON_FROM_LIBDIR}"
  RINGFRAG_PYTHON_DIR="${PROJECT_SOURCE_DIR}/python"
  RINGFRAG_PYTHON_EXECUTABLE="${RINGFRAG_PYTHON_EXECUTABLE}")
if(RINGFRAG_MPI)
  target_link_libraries(ringfrag_compare PRIVATE MPI::MPI_CXX)
  target_compile_definitions(ringfrag_compare PRIVATE RINGFRAG_HAVE_MPI)
endif()
