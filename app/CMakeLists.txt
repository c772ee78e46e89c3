# SPDX-License-Identifier: GPL-3.0-or-later
# ringfrag-program: the command line itself. ringfrag: what users run, a launcher that blocks
# SIGINT / SIGTERM and execs ringfrag-program next to it (launcher.cpp says why).
# The parameter registry of the whole program (program_parameters.hpp), a library of its own so
# that the tests build the same registry as the program.
add_library(ringfrag_app_parameters STATIC program_parameters.cpp)
target_include_directories(ringfrag_app_parameters PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(ringfrag_app_parameters PUBLIC ringfrag_compare PRIVATE ringfrag_warnings)

# The sub-commands and the jobs behind them (jobs.hpp): the program's main.cpp and the Python
# module (python_module.cpp) are two front ends of this one library. Position-independent, as
# everything the module links.
add_library(ringfrag_app STATIC failure.cpp registry.cpp methods.cpp jobs.cpp cmd_mesh.cpp
  cmd_config.cpp cmd_run.cpp cmd_sweep.cpp cmd_calibrate.cpp cmd_compare.cpp)
target_include_directories(ringfrag_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ringfrag_app PUBLIC ringfrag_app_parameters ringfrag_compare ringfrag_dem
  ringfrag_common CLI11::CLI11 PRIVATE ringfrag_warnings)
set_target_properties(ringfrag_app ringfrag_app_parameters PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(RINGFRAG_MPI OR RINGFRAG_FEM)
  target_link_libraries(ringfrag_app PUBLIC MPI::MPI_CXX)
  target_compile_definitions(ringfrag_app PRIVATE RINGFRAG_HAVE_MPI)
endif()
# The FEM solver and the PETSc solve are plugins (common/plugin.hpp): the program links only the
# FEM's method part and opens libringfrag-fem.so on the first FEM run, which is built with it.
if(RINGFRAG_FEM)
  target_link_libraries(ringfrag_app PUBLIC ringfrag_fem_method)
  target_compile_definitions(ringfrag_app PRIVATE RINGFRAG_HAVE_FEM)
  add_dependencies(ringfrag_app ringfrag_fem)
endif()

add_executable(ringfrag_program main.cpp)
set_target_properties(ringfrag_program PROPERTIES OUTPUT_NAME ringfrag-program)
target_link_libraries(ringfrag_program PRIVATE ringfrag_app ringfrag_warnings)

# ringfrag._native, the Python module that runs the same jobs in-process (docs/python.md):
# built into build/python/ringfrag, which ringfrag/__init__.py adds to the package's path, and
# installed into the installed package.
if(RINGFRAG_PYTHON_MODULE)
  # NO_EXTRAS: no link-time optimisation of the whole program into the module (minutes of link;
# the solvers' code is compiled as for the program).
  pybind11_add_module(ringfrag_python MODULE NO_EXTRAS python_module.cpp)
  target_link_libraries(ringfrag_python PRIVATE ringfrag_app ringfrag_warnings)
  if(RINGFRAG_MPI OR RINGFRAG_FEM)
    target_compile_definitions(ringfrag_python PRIVATE RINGFRAG_HAVE_MPI)
  endif()
  set_target_properties(ringfrag_python PROPERTIES OUTPUT_NAME _native
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/ringfrag
    BUILD_RPATH ${RINGFRAG_LIBRARY_DIR}
    INSTALL_RPATH "$ORIGIN/${RINGFRAG_LIBDIR_FROM_PYTHON}")
  install(TARGETS ringfrag_python LIBRARY DESTINATION ${RINGFRAG_INSTALL_DATADIR}/python/ringfrag)
endif()


add_executable(ringfrag launcher.cpp)
target_link_libraries(ringfrag PRIVATE ringfrag_warnings)
# Where the installed launcher finds the program, relative to its own directory.
file(RELATIVE_PATH RINGFRAG_PROGRAM_FROM_BIN ${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}
  ${CMAKE_INSTALL_PREFIX}/${RINGFRAG_INSTALL_LIBEXECDIR}/ringfrag-program)
target_compile_definitions(ringfrag PRIVATE RINGFRAG_PROGRAM_FROM_BIN="${RINGFRAG_PROGRAM_FROM_BIN}")
file(RELATIVE_PATH RINGFRAG_LIBDIR_FROM_LIBEXEC ${CMAKE_INSTALL_PREFIX}/${RINGFRAG_INSTALL_LIBEXECDIR}
  ${CMAKE_INSTALL_PREFIX}/${RINGFRAG_INSTALL_LIBDIR})
set_target_properties(ringfrag_program PROPERTIES
  INSTALL_RPATH "$ORIGIN/${RINGFRAG_LIBDIR_FROM_LIBEXEC}" INSTALL_RPATH_USE_LINK_PATH ON)
install(TARGETS ringfrag RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ringfrag_program RUNTIME DESTINATION ${RINGFRAG_INSTALL_LIBEXECDIR})
add_dependencies(ringfrag ringfrag_program)
