# SPDX-License-Identifier: GPL-3.0-or-later
# The explicit cohesive FEM solver (docs/fem.md): gmsh meshes the cells, deal.II holds the
# triangulation, finite element, DoF numbering and the distributed (ghosted) vectors.
add_library(ringfrag_fem
  src/cohesive_law.cpp
  src/fem_parameters.cpp
  src/mpi_helpers.cpp
  src/time_step.cpp
  src/fem_mesh.cpp
  src/fem_model.cpp
  src/fem_wave_speed.cpp
  src/fem_material.cpp
  src/fem_run.cpp
  src/fem_method.cpp
)
target_include_directories(ringfrag_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# deal.II's include list names /usr/include itself, which must not become a SYSTEM directory
# (it would break libstdc++'s #include_next).
set(RINGFRAG_DEAL_II_INCLUDES ${DEAL_II_INCLUDE_DIRS})
list(REMOVE_ITEM RINGFRAG_DEAL_II_INCLUDES /usr/include)
target_include_directories(ringfrag_fem SYSTEM PUBLIC ${RINGFRAG_DEAL_II_INCLUDES} ${GMSH_INCLUDE_DIR})
# deal.II's headers instantiate code of its dependencies (TBB, Trilinos' Teuchos, ...): link the
# release library with everything its configuration lists.
target_link_libraries(ringfrag_fem
  PUBLIC ringfrag_common ${DEAL_II_LIBRARIES_RELEASE} MPI::MPI_CXX
  PRIVATE ringfrag_warnings ${GMSH_LIBRARY} Eigen3::Eigen)
# The element and interface kernels, the interface laws and the time-step bound: no FMA
# contraction, so the results do not depend on which instruction set a machine offers; no errno
# from sqrt, so the loops vectorise.
set_source_files_properties(src/fem_model.cpp src/cohesive_law.cpp src/time_step.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
