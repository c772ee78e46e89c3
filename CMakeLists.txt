# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.24)
project(ringfrag VERSION 0.1.0 LANGUAGES C CXX)

option(RINGFRAG_FEM "Build the deal.II cohesive FEM solver (needs libdeal.ii-dev, libgmsh-dev)" ON)
option(RINGFRAG_WERROR "Treat compiler warnings in ringfrag's own code as errors" ON)
option(RINGFRAG_TESTS "Build the test suite" ON)
option(RINGFRAG_BENCH "Build the benchmarks" ON)
option(RINGFRAG_MPI "Spread sweeps over MPI ranks (needs libopenmpi-dev)" ON)
option(RINGFRAG_PYTHON_MODULE "Build ringfrag._native, the in-process Python module (needs pybind11-dev, python3-dev)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The executable lands at build/ringfrag; the shared libraries and the plugins, which lie beside
# libringfrag-common.so (common/plugin.hpp), in build/lib.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set(RINGFRAG_LIBRARY_DIR ${CMAKE_BINARY_DIR}/lib)
# Installed (cmake --install, README "Install"): bin/ringfrag, the program in libexec/ringfrag,
# the shared libraries and plugins in lib/ringfrag (private to the program, found through its
# RUNPATH), the Python package, examples and docs in share.
include(GNUInstallDirs)
set(RINGFRAG_INSTALL_LIBDIR ${CMAKE_INSTALL_LIBDIR}/ringfrag)
set(RINGFRAG_INSTALL_LIBEXECDIR ${CMAKE_INSTALL_LIBEXECDIR}/ringfrag)
set(RINGFRAG_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/ringfrag)

find_package(CGAL REQUIRED)
# deal.II links the MPI flavour of HDF5 (Debian's libhdf5-openmpi): with the FEM on, common/
# uses the same one, so that a single libhdf5 is loaded in every process.
if(RINGFRAG_FEM)
  set(HDF5_PREFER_PARALLEL TRUE)
endif()
find_package(HDF5 REQUIRED COMPONENTS C)
if(RINGFRAG_FEM AND NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "RINGFRAG_FEM=ON needs the MPI HDF5 that deal.II links (libhdf5-openmpi-dev)")
endif()
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# The figures are drawn by python/ringfrag (matplotlib, numpy, h5py from Debian) with Debian's
# interpreter, which has those packages (a python3 earlier on the PATH may not).
if(EXISTS /usr/bin/python3)
  set(RINGFRAG_PYTHON_DEFAULT /usr/bin/python3)
else()
  set(RINGFRAG_PYTHON_DEFAULT python3)
endif()
set(RINGFRAG_PYTHON_EXECUTABLE ${RINGFRAG_PYTHON_DEFAULT} CACHE STRING
  "Python 3 interpreter that draws the figures (env RINGFRAG_PYTHON3 overrides it at run time)")
if(RINGFRAG_PYTHON_MODULE)
  # The module is for the interpreter that draws the figures (Debian's, with numpy).
  set(Python_EXECUTABLE ${RINGFRAG_PYTHON_EXECUTABLE})
  find_package(Python 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.10 REQUIRED CONFIG)
  file(RELATIVE_PATH RINGFRAG_LIBDIR_FROM_PYTHON
    ${CMAKE_INSTALL_PREFIX}/${RINGFRAG_INSTALL_DATADIR}/python/ringfrag
    ${CMAKE_INSTALL_PREFIX}/${RINGFRAG_INSTALL_LIBDIR})
endif()
if(RINGFRAG_MPI OR RINGFRAG_FEM)
  find_package(MPI REQUIRED COMPONENTS C CXX)
  # The static solves of the material probe (common/sparse_solver.hpp); without PETSc they fall
  # back to a direct solve on one process.
  pkg_check_modules(PETSC IMPORTED_TARGET PETSc)
endif()
if(RINGFRAG_FEM)
  find_package(deal.II 9.4 REQUIRED HINTS /usr/share/cmake/deal.II)
  find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
  find_library(GMSH_LIBRARY gmsh REQUIRED)
endif()

# Warnings for our own targets only (third-party headers come in as SYSTEM).
add_library(ringfrag_warnings INTERFACE)
target_compile_options(ringfrag_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${RINGFRAG_WERROR}>:-Werror>)

add_subdirectory(common)
add_subdirectory(dem)
if(RINGFRAG_FEM)
  add_subdirectory(fem)
endif()
add_subdirectory(compare)
add_subdirectory(app)

install(DIRECTORY python/ringfrag DESTINATION ${RINGFRAG_INSTALL_DATADIR}/python
  PATTERN __pycache__ EXCLUDE)
# `import ringfrag` with Debian's python3 after the package is installed (prefix /usr): a .pth in
# its dist-packages names the package's folder (an install elsewhere sets PYTHONPATH instead).
install(CODE "file(WRITE \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/python3/dist-packages/ringfrag.pth\"
  \"\${CMAKE_INSTALL_PREFIX}/${RINGFRAG_INSTALL_DATADIR}/python\\n\")")
install(DIRECTORY examples DESTINATION ${RINGFRAG_INSTALL_DATADIR})
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR})

# A Debian package of the installed tree (`cpack -G DEB` in the build directory, README
# "Install"): its library dependencies from dpkg-shlibdeps, plus what it runs (the figures'
# Python packages, Open MPI's orted for the singleton start of MPI).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME ringfrag)
set(CPACK_PACKAGE_VENDOR "ringfrag")
set(CPACK_PACKAGE_CONTACT "ringfrag developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
  "explosive fragmentation of brittle rings: polygon-beam DEM and cohesive FEM on one mesh")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS
  "python3, python3-numpy, python3-h5py, python3-matplotlib, python3-pandas")
if(RINGFRAG_MPI OR RINGFRAG_FEM)
  string(APPEND CPACK_DEBIAN_PACKAGE_DEPENDS ", openmpi-bin")
endif()
# prerm: the byte code an import by root left in the package's folder goes with the package.
set(RINGFRAG_DEB_PYTHON_PACKAGE ${CPACK_PACKAGING_INSTALL_PREFIX}/${RINGFRAG_INSTALL_DATADIR}/python/ringfrag)
configure_file(cmake/deb-prerm.in ${CMAKE_BINARY_DIR}/deb/prerm @ONLY
  FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_BINARY_DIR}/deb/prerm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
include(CPack)

if(RINGFRAG_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RINGFRAG_BENCH)
  add_subdirectory(bench)
endif()
