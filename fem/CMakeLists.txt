# SPDX-License-Identifier: GPL-3.0-or-later
# The explicit cohesive FEM solver (docs/fem.md): gmsh meshes the cells, deal.II holds the
# triangulation, finite element, DoF numbering and the distributed (ghosted) vectors.
#
# Two parts (fem_solver.hpp): ringfrag_fem_method, the method as the program registers it (its
# description, parameters and laws, no deal.II), linked into the program; ringfrag_fem, the
# solver, the shared library libringfrag-fem.so that the program opens on the first FEM run
# (common/plugin.hpp), so that the commands that run no FEM start without deal.II, gmsh and
# Trilinos. The tests link ringfrag_fem directly (it holds the method part as well).
add_library(ringfrag_fem_method STATIC
  src/cohesive_law.cpp
  src/fem_parameters.cpp
  src/fem_method.cpp
)
target_include_directories(ringfrag_fem_method PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ringfrag_fem_method PUBLIC ringfrag_common PRIVATE ringfrag_warnings)
# Its objects end up inside libringfrag-fem.so too.
set_target_properties(ringfrag_fem_method PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(ringfrag_fem SHARED
  src/time_step.cpp
  src/fem_mesh.cpp
  src/fem_model.cpp
  src/fem_wave_speed.cpp
  src/fem_material.cpp
  src/fem_run.cpp
  src/fem_solver.cpp
)
set_target_properties(ringfrag_fem PROPERTIES OUTPUT_NAME ringfrag-fem
  LIBRARY_OUTPUT_DIRECTORY ${RINGFRAG_LIBRARY_DIR})
target_include_directories(ringfrag_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# deal.II's include list names /usr/include itself, which must not become a SYSTEM directory
# (it would break libstdc++'s #include_next).
set(RINGFRAG_DEAL_II_INCLUDES ${DEAL_II_INCLUDE_DIRS})
list(REMOVE_ITEM RINGFRAG_DEAL_II_INCLUDES /usr/include)
target_include_directories(ringfrag_fem SYSTEM PUBLIC ${RINGFRAG_DEAL_II_INCLUDES} ${GMSH_INCLUDE_DIR})
# deal.II's headers instantiate code of its dependencies (TBB, Trilinos' Teuchos, ...): link the
# release library with everything its configuration lists. The method part goes in whole, so
# that a test linking ringfrag_fem has fem_method() and the parameters from the one library.
target_link_libraries(ringfrag_fem
  PUBLIC ringfrag_common ${DEAL_II_LIBRARIES_RELEASE} MPI::MPI_CXX
  PRIVATE ringfrag_warnings ${GMSH_LIBRARY} Eigen3::Eigen
          $<LINK_LIBRARY:WHOLE_ARCHIVE,ringfrag_fem_method>)
target_compile_options(ringfrag_fem PRIVATE -fno-semantic-interposition)
# The element and interface kernels, the interface laws and the time-step bound: no FMA
# contraction, so the results do not depend on which instruction set a machine offers; no errno
# from sqrt, so the loops vectorise.
set_source_files_properties(src/fem_model.cpp src/cohesive_law.cpp src/time_step.cpp PROPERTIES
  COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
# The material probe's static solve opens the PETSc plugin (common/plugin.hpp).
if(TARGET ringfrag_petsc)
  add_dependencies(ringfrag_fem ringfrag_petsc)
endif()
set_target_properties(ringfrag_fem PROPERTIES INSTALL_RPATH "$ORIGIN" INSTALL_RPATH_USE_LINK_PATH ON)
install(TARGETS ringfrag_fem LIBRARY DESTINATION ${RINGFRAG_INSTALL_LIBDIR})
