# SPDX-License-Identifier: GPL-3.0-or-later
find_package(GTest REQUIRED)
include(GoogleTest)

# ringfrag_add_test(<name> <source> [MPI_MAIN] [CLI] [LIBS ...]): one GoogleTest executable,
# every TEST in it registered with CTest.
# With MPI_MAIN the test gets a main that initialises MPI (tests/support/mpi_gtest_main.cpp).
# With CLI the test runs the `ringfrag` executable (RINGFRAG_BINARY,
# tests/support/ringfrag_cli.hpp): the executable is built before the test, and
# RINGFRAG_HAVE_FEM tells the test whether that executable has the FEM.
function(ringfrag_add_test name source)
  cmake_parse_arguments(ARG "MPI_MAIN;CLI" "" "LIBS" ${ARGN})
  if(ARG_MPI_MAIN)
    add_executable(${name} ${source} support/mpi_gtest_main.cpp)
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} ringfrag_warnings GTest::gtest MPI::MPI_CXX)
  else()
    add_executable(${name} ${source})
    target_link_libraries(${name} PRIVATE ${ARG_LIBS} ringfrag_warnings GTest::gtest GTest::gtest_main)
  endif()
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    RINGFRAG_BINARY="$<TARGET_FILE:ringfrag>"
    RINGFRAG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(ARG_CLI)
    add_dependencies(${name} ringfrag)
    if(RINGFRAG_FEM)
      target_compile_definitions(${name} PRIVATE RINGFRAG_HAVE_FEM)
    endif()
  endif()
  # ctest runs two tests at once on this 2-core machine: one OpenMP thread each (tests that
  # need two set it themselves), and a wave-speed cache inside the build tree.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900
    ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;RINGFRAG_CACHE_DIR=${CMAKE_BINARY_DIR}/cache")
endfunction()

# common/
ringfrag_add_test(test_config unit/test_config.cpp LIBS ringfrag_common)
ringfrag_add_test(test_polygon unit/test_polygon.cpp LIBS ringfrag_common)
ringfrag_add_test(test_ring_mesh unit/test_ring_mesh.cpp LIBS ringfrag_common)
ringfrag_add_test(test_fragments unit/test_fragments.cpp LIBS ringfrag_common)
ringfrag_add_test(test_run_result unit/test_run_result.cpp LIBS ringfrag_common)
ringfrag_add_test(test_picture unit/test_picture.cpp LIBS ringfrag_common PkgConfig::CAIRO)
ringfrag_add_test(test_cli cli/test_cli.cpp CLI LIBS ringfrag_common)
# --version, provenance in every result, units on every dataset
ringfrag_add_test(test_provenance cli/test_provenance.cpp CLI LIBS ringfrag_common)
target_compile_definitions(test_provenance PRIVATE RINGFRAG_PROJECT_VERSION="${PROJECT_VERSION}"
  RINGFRAG_BUILD_TYPE_NAME="${CMAKE_BUILD_TYPE}")
# SIGINT / SIGTERM at start-up, in set-up that cannot poll, in a campaign
ringfrag_add_test(test_interruption cli/test_interruption.cpp CLI LIBS ringfrag_common)

# what ParaView reads: snapshot times, the last step's fragment arrays, the links' states
ringfrag_add_test(test_run_xdmf cli/test_run_xdmf.cpp CLI LIBS ringfrag_common)
# ParaView (pvpython under xvfb-run) opens a DEM and a FEM run.xdmf and colours the last step by
# fragment type; skipped (exit 77) where Debian's paraview is not installed, as in CI (it is not
# in scripts/debian-packages.txt: too heavy for the CI image).
if(RINGFRAG_FEM)
  set(RINGFRAG_PARAVIEW_METHODS fem)
endif()
add_test(NAME paraview_run_xdmf
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/paraview/test_paraview.sh $<TARGET_FILE:ringfrag>
    ${CMAKE_CURRENT_BINARY_DIR}/paraview_run_xdmf ${RINGFRAG_PARAVIEW_METHODS})
set_tests_properties(paraview_run_xdmf PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
  ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;RINGFRAG_CACHE_DIR=${CMAKE_BINARY_DIR}/cache")
# The fault battery (faults/fault_battery.sh): real faults — a disk that fills up under every
# command that writes, signals to the ranks of an MPI launch; skipped (exit 77) where it can
# neither mount a tmpfs nor start mpirun.
add_test(NAME fault_battery
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/faults/fault_battery.sh $<TARGET_FILE:ringfrag>
    ${RINGFRAG_PYTHON_EXECUTABLE})
set_tests_properties(fault_battery PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900
  ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
# checkpoints and --restart (bit-identical continuation), plain log progress
ringfrag_add_test(test_restart cli/test_restart.cpp CLI LIBS ringfrag_common)

# failed writes at every output file (RINGFRAG_FAIL_WRITE), directory ownership
ringfrag_add_test(test_output_faults cli/test_output_faults.cpp CLI LIBS ringfrag_common)

# dem/
ringfrag_add_test(test_beam_law unit/test_beam_law.cpp LIBS ringfrag_dem)
ringfrag_add_test(test_gear unit/test_gear.cpp LIBS ringfrag_dem)
ringfrag_add_test(test_verlet unit/test_verlet.cpp LIBS ringfrag_dem)
ringfrag_add_test(test_contact unit/test_contact.cpp LIBS ringfrag_dem CGAL::CGAL)
ringfrag_add_test(test_dem_physics physics/test_dem_physics.cpp LIBS ringfrag_dem)
ringfrag_add_test(test_dem_phenomenology physics/test_dem_phenomenology.cpp LIBS ringfrag_dem)

# regression/
ringfrag_add_test(test_regression regression/test_regression.cpp CLI LIBS ringfrag_common)
ringfrag_add_test(test_statistics unit/test_statistics.cpp LIBS ringfrag_common)
# the τ window against synthetic samples and against libplfit (libplfit-dev) on the same samples
pkg_check_modules(PLFIT REQUIRED IMPORTED_TARGET libplfit)
ringfrag_add_test(test_power_law_window unit/test_power_law_window.cpp
  LIBS ringfrag_common PkgConfig::PLFIT)

# campaigns: the sweep through the executable, also under mpirun -np 2
ringfrag_add_test(test_sweep cli/test_sweep.cpp CLI LIBS ringfrag_common)
ringfrag_add_test(test_method_registry unit/test_method_registry.cpp LIBS ringfrag_app_parameters ringfrag_dem)
# a third method (free flight) added through the registry in the test runs a campaign
ringfrag_add_test(test_toy_method unit/test_toy_method.cpp LIBS ringfrag_app_parameters ringfrag_dem)
# a statistic of the runs registered in the test becomes a column of tables/points.csv
ringfrag_add_test(test_run_statistics unit/test_run_statistics.cpp LIBS ringfrag_app_parameters ringfrag_dem)
# a campaign with failing runs (a toy method), also through `ringfrag analyze` and `sweep`
ringfrag_add_test(test_sweep_failures unit/test_sweep_failures.cpp CLI LIBS ringfrag_app_parameters ringfrag_dem)
# a campaign owns its runs: identity in the journals, journal lines checked, the directory lock
ringfrag_add_test(test_campaign_identity cli/test_campaign_identity.cpp CLI LIBS ringfrag_common)
# one writer per output directory: the lock of every command that writes one
ringfrag_add_test(test_directory_lock cli/test_directory_lock.cpp CLI LIBS ringfrag_common)
# the configuration and journal readers on random and mutated inputs (fixed seed)
set(RINGFRAG_FUZZ_READERS_LIBS ringfrag_app_parameters ringfrag_dem)
if(RINGFRAG_FEM)
  list(APPEND RINGFRAG_FUZZ_READERS_LIBS ringfrag_fem)
endif()
ringfrag_add_test(test_fuzz_readers unit/test_fuzz_readers.cpp CLI LIBS ${RINGFRAG_FUZZ_READERS_LIBS})
# the comparison harness: arms, verdicts, synthetic campaigns, and `ringfrag compare` end to end
# sweep.keep_states: the kept final states of a DEM campaign in-process, of an FEM one through the executable
ringfrag_add_test(test_kept_states unit/test_kept_states.cpp CLI LIBS ringfrag_app_parameters ringfrag_dem)
# sweep.refine: the bisection of the characteristic rates and their bootstrap errors, synthetic
ringfrag_add_test(test_refinement unit/test_refinement.cpp LIBS ringfrag_app_parameters)
# the analysis tables (points.csv, histograms.csv) of hand-made runs
ringfrag_add_test(test_campaign_tables unit/test_campaign_tables.cpp LIBS ringfrag_app_parameters ringfrag_dem)
ringfrag_add_test(test_comparison unit/test_comparison.cpp CLI LIBS ringfrag_app_parameters ringfrag_dem)
if(RINGFRAG_MPI)
  # the same campaign over two MPI ranks (run_sweep_mpi), started by test_sweep_failures
  add_executable(sweep_failures_mpi_worker mpi/sweep_failures_mpi_worker.cpp)
  target_link_libraries(sweep_failures_mpi_worker PRIVATE ringfrag_app_parameters ringfrag_dem
    ringfrag_warnings MPI::MPI_CXX)
  add_dependencies(test_sweep_failures sweep_failures_mpi_worker)
  target_compile_definitions(test_sweep_failures PRIVATE
    RINGFRAG_SWEEP_FAILURES_MPI_WORKER="$<TARGET_FILE:sweep_failures_mpi_worker>")
endif()

# the material probe of the calibration (common/material_probe.hpp) on both methods
if(RINGFRAG_FEM)
  ringfrag_add_test(test_material_probe physics/test_material_probe.cpp
    LIBS ringfrag_dem ringfrag_fem MPI_MAIN)
  target_compile_definitions(test_material_probe PRIVATE RINGFRAG_HAVE_FEM)
  # the static solves over 1 and 2 MPI ranks (PETSc), started by test_material_probe
  add_executable(material_probe_mpi_worker mpi/material_probe_mpi_worker.cpp)
  target_link_libraries(material_probe_mpi_worker PRIVATE ringfrag_dem ringfrag_fem
    ringfrag_warnings MPI::MPI_CXX)
  ringfrag_add_test(test_material_probe_mpi mpi/test_material_probe_mpi.cpp)
  # the FEM calibrated to the DEM (compare/calibration.hpp)
  ringfrag_add_test(test_calibration physics/test_calibration.cpp
    LIBS ringfrag_app_parameters ringfrag_dem ringfrag_fem MPI_MAIN)
  # DEM against the calibrated FEM through `ringfrag compare`
  ringfrag_add_test(test_compare_methods physics/test_compare_methods.cpp CLI LIBS ringfrag_common)
  add_dependencies(test_material_probe_mpi material_probe_mpi_worker)
  target_compile_definitions(test_material_probe_mpi PRIVATE
    RINGFRAG_MATERIAL_PROBE_MPI_WORKER="$<TARGET_FILE:material_probe_mpi_worker>")
else()
  ringfrag_add_test(test_material_probe physics/test_material_probe.cpp LIBS ringfrag_dem)
endif()

# fem/
if(RINGFRAG_FEM)
  ringfrag_add_test(test_cohesive_law unit/test_cohesive_law.cpp LIBS ringfrag_fem)
  ringfrag_add_test(test_fem_physics physics/test_fem_physics.cpp LIBS ringfrag_fem MPI_MAIN)
  ringfrag_add_test(test_fem_phenomenology physics/test_fem_phenomenology.cpp LIBS ringfrag_fem MPI_MAIN)
  ringfrag_add_test(test_fem_robustness physics/test_fem_robustness.cpp LIBS ringfrag_fem MPI_MAIN)
  # `ringfrag fem` through the executable, on 1 and 2 MPI ranks
  ringfrag_add_test(test_fem_mpi cli/test_fem_mpi.cpp CLI LIBS ringfrag_common)
endif()

# python/ringfrag: the reader against a run and a campaign made by the executable, the figures
# of that campaign (skipped, with the reason, without python3-matplotlib). One test process.
# the installed tree (cmake --install into a temporary prefix) runs on its own: the program, the
# plugins, the figures' Python package; the package alone installs with pip
if(RINGFRAG_FEM)
  set(RINGFRAG_INSTALL_TEST_FEM 1)
else()
  set(RINGFRAG_INSTALL_TEST_FEM 0)
endif()
add_test(NAME install_tree
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/test_install.sh ${CMAKE_BINARY_DIR}
    ${PROJECT_SOURCE_DIR} ${RINGFRAG_INSTALL_TEST_FEM} ${RINGFRAG_PYTHON_EXECUTABLE})
set_tests_properties(install_tree PROPERTIES TIMEOUT 900)
add_test(NAME python_ringfrag
  COMMAND ${RINGFRAG_PYTHON_EXECUTABLE} -m unittest discover -v -s ${CMAKE_CURRENT_SOURCE_DIR}/python -t ${CMAKE_CURRENT_SOURCE_DIR}/python)
set_tests_properties(python_ringfrag PROPERTIES TIMEOUT 900 LABELS python
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${CMAKE_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/python;RINGFRAG_BINARY=$<TARGET_FILE:ringfrag>;OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;RINGFRAG_CACHE_DIR=${CMAKE_BINARY_DIR}/cache")
# What a referee sees: every figure of the committed campaigns and comparisons (docs/) and of a
# small campaign, measured with matplotlib's geometry (no legend over a data point, no two series
# alike, no empty panel, no τ at its fit's bound drawn as a value).
add_test(NAME python_figure_geometry
  COMMAND ${RINGFRAG_PYTHON_EXECUTABLE} -m unittest -v check_figure_geometry
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
set_tests_properties(python_figure_geometry PROPERTIES TIMEOUT 600 LABELS python
  ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR}/python;RINGFRAG_BINARY=$<TARGET_FILE:ringfrag>;RINGFRAG_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE;RINGFRAG_CACHE_DIR=${CMAKE_BINARY_DIR}/cache")
