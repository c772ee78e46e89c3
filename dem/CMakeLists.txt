# SPDX-License-Identifier: GPL-3.0-or-later
add_library(ringfrag_dem
  src/beam_law.cpp
  src/breaking_rule_registry.cpp
  src/breaking_rules/strain_rotation.cpp
  src/gear_integrator.cpp
  src/verlet_integrator.cpp
  src/contact_geometry.cpp
  src/contact_law.cpp
  src/cell_list.cpp
  src/contact_set.cpp
  src/dem_model.cpp
  src/dem_parameters.cpp
  src/wave_speed.cpp
  src/dem_material.cpp
  src/dem_run.cpp
  src/dem_method.cpp
)
target_include_directories(ringfrag_dem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ringfrag_dem PUBLIC ringfrag_common OpenMP::OpenMP_CXX PRIVATE ringfrag_warnings Eigen3::Eigen)
# The beam, Gear and Verlet kernels and every registered breaking rule's file (its instance of the beam
# kernel): no FMA contraction, so every instruction-set clone of the beam kernel
# (see beam_kernel.hpp) and every thread count gives bit-identical results; no errno from sqrt and
# no FP-trap semantics, so the branch-free beam loop vectorises. None of these changes a value.
set_source_files_properties(src/beam_law.cpp src/gear_integrator.cpp src/verlet_integrator.cpp
  src/breaking_rules/strain_rotation.cpp
  PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
# Position-independent, so that the Python module (app/) links it too; without semantic
# interposition the compiler inlines and calls within the library as it does for the program.
set_target_properties(ringfrag_dem PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(ringfrag_dem PRIVATE -fno-semantic-interposition)
# The material probe's static solve opens the PETSc plugin (common/plugin.hpp).
if(TARGET ringfrag_petsc)
  add_dependencies(ringfrag_dem ringfrag_petsc)
endif()
