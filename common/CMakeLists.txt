# SPDX-License-Identifier: GPL-3.0-or-later
add_library(ringfrag_common
  src/config.cpp
  src/parameters.cpp
  src/lattice.cpp
  src/ring_mesh.cpp
  src/polygon.cpp
  src/fragments.cpp
  src/ensemble_statistics.cpp
  src/fits.cpp
  src/power_law_window.cpp
  src/characteristic_rates.cpp
  src/two_sample_tests.cpp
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
  src/method.cpp
  src/wave_probe.cpp
  src/sparse_solver.cpp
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
target_include_directories(ringfrag_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
set_source_files_properties(src/provenance.cpp PROPERTIES COMPILE_DEFINITIONS
  "RINGFRAG_VERSION=\"${PROJECT_VERSION}\";RINGFRAG_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
# cairo: picture.cpp (the per-run pictures); the campaign charts are compare/'s.
target_link_libraries(ringfrag_common
  PUBLIC nlohmann_json::nlohmann_json fmt::fmt
  PRIVATE ringfrag_warnings CGAL::CGAL tomlplusplus::tomlplusplus hdf5::hdf5 PkgConfig::CAIRO)
target_include_directories(ringfrag_common SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_link_libraries(ringfrag_common PUBLIC ${HDF5_C_LIBRARIES})
if(HDF5_IS_PARALLEL)
  # The MPI flavour of hdf5.h includes mpi.h.
  target_link_libraries(ringfrag_common PUBLIC MPI::MPI_C)
endif()
# The static solver: PETSc (CG + GAMG over MPI) when found, else Eigen's direct solver.
if(PETSC_FOUND)
  target_link_libraries(ringfrag_common PRIVATE PkgConfig::PETSC MPI::MPI_C)
  target_compile_definitions(ringfrag_common PRIVATE RINGFRAG_HAVE_PETSC)
endif()
# The thread that waits for SIGINT / SIGTERM (interruption.cpp).
find_package(Threads REQUIRED)
target_link_libraries(ringfrag_common PRIVATE Threads::Threads)
# Eigen: the least-squares strain fits of the material probe (and the direct solve without PETSc).
target_link_libraries(ringfrag_common PRIVATE Eigen3::Eigen)
