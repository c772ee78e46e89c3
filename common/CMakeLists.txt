# SPDX-License-Identifier: GPL-3.0-or-later
add_library(ringfrag_common SHARED
  src/config.cpp
  src/parameters.cpp
  src/lattice.cpp
  src/ring_mesh.cpp
  src/polygon.cpp
  src/fragments.cpp
  src/statistics/ensemble_statistics.cpp
  src/statistics/fits.cpp
  src/statistics/power_law_window.cpp
  src/statistics/characteristic_rates.cpp
  src/statistics/two_sample_tests.cpp
  src/hdf5_file.cpp
  src/mesh_io.cpp
  src/picture.cpp
  src/checksum.cpp
  src/directory_lock.cpp
  src/output_dir.cpp
  src/interruption.cpp
  src/memory_limit.cpp
  src/run_output.cpp
  src/checkpoint.cpp
  src/run_result.cpp
  src/run_files.cpp
  src/errors.cpp
  src/suggestion.cpp
  src/method.cpp
  src/wave_probe.cpp
  src/sparse_solver.cpp
  src/plugin.cpp
  src/mpi_process.cpp
  src/material_probe.cpp
  src/provenance.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/build_commit.cpp
)
# The commit of the tree, looked up at every build (cmake/build_info.cmake rewrites the file only
# when it changes); version and build type are configure-time facts.
add_custom_target(ringfrag_build_commit
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_commit.cpp
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/build_commit.cpp
          -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake
  COMMENT "ringfrag: looking up the commit of the tree" VERBATIM)
add_dependencies(ringfrag_common ringfrag_build_commit)
# A shared library, so that the plugins (common/plugin.hpp) and the program share one copy of
# its state (the stop request, the files to remove on a stop, the caches' locks). Calls inside
# it bind locally, so that it optimises as a static library would.
set_target_properties(ringfrag_common PROPERTIES OUTPUT_NAME ringfrag-common
  LIBRARY_OUTPUT_DIRECTORY ${RINGFRAG_LIBRARY_DIR})
target_compile_options(ringfrag_common PRIVATE -fno-semantic-interposition)
target_include_directories(ringfrag_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_source_files_properties(src/provenance.cpp PROPERTIES COMPILE_DEFINITIONS
  "RINGFRAG_VERSION=\"${PROJECT_VERSION}\";RINGFRAG_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
# cairo: picture.cpp (the per-run pictures); the campaign charts are compare/'s.
target_link_libraries(ringfrag_common
  PUBLIC nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE ringfrag_warnings CGAL::CGAL tomlplusplus::tomlplusplus hdf5::hdf5 PkgConfig::CAIRO)
target_include_directories(ringfrag_common SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(ringfrag_common PUBLIC ${HDF5_C_LIBRARIES})
# MPI, started when first needed (common/mpi_process.hpp); the MPI flavour of hdf5.h includes
# mpi.h as well.
if(TARGET MPI::MPI_C)
  target_link_libraries(ringfrag_common PUBLIC MPI::MPI_C)
  target_compile_definitions(ringfrag_common PRIVATE RINGFRAG_HAVE_MPI)
  # The C interface only: mpi.h would otherwise pull Open MPI's deprecated C++ bindings into
  # every object that includes it.
  target_compile_definitions(ringfrag_common PUBLIC OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  # The collectives of a method spread over ranks (mpi_collectives.hpp).
  target_sources(ringfrag_common PRIVATE src/mpi_collectives.cpp)
endif()
# The static solver: PETSc (CG + GAMG over MPI) when found, else Eigen's direct solver.
# The static solve's PETSc part is a plugin (common/plugin.hpp), opened on the first solve.
if(PETSC_FOUND)
  target_compile_definitions(ringfrag_common PRIVATE RINGFRAG_HAVE_PETSC)
  add_library(ringfrag_petsc MODULE src/sparse_solver_petsc.cpp)
  set_target_properties(ringfrag_petsc PROPERTIES OUTPUT_NAME ringfrag-petsc PREFIX lib
    LIBRARY_OUTPUT_DIRECTORY ${RINGFRAG_LIBRARY_DIR})
  target_link_libraries(ringfrag_petsc PRIVATE ringfrag_common ringfrag_warnings PkgConfig::PETSC
    MPI::MPI_C)
endif()
target_link_libraries(ringfrag_common PRIVATE ${CMAKE_DL_LIBS})
# The thread that waits for SIGINT / SIGTERM (interruption.cpp).
find_package(Threads REQUIRED)
target_link_libraries(ringfrag_common PRIVATE Threads::Threads)
# Eigen: the least-squares strain fits of the material probe (and the direct solve without PETSc).
target_link_libraries(ringfrag_common PRIVATE Eigen3::Eigen)

# Installed beside the plugins (common/plugin.hpp finds them by this library's directory).
install(TARGETS ringfrag_common LIBRARY DESTINATION ${RINGFRAG_INSTALL_LIBDIR})
if(TARGET ringfrag_petsc)
  set_target_properties(ringfrag_petsc PROPERTIES INSTALL_RPATH "$ORIGIN"
    INSTALL_RPATH_USE_LINK_PATH ON)
  install(TARGETS ringfrag_petsc LIBRARY DESTINATION ${RINGFRAG_INSTALL_LIBDIR})
endif()
