# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(ringfrag main.cpp registry.cpp methods.cpp cmd_mesh.cpp cmd_config.cpp cmd_run.cpp cmd_sweep.cpp
  cmd_calibrate.cpp cmd_compare.cpp)
target_link_libraries(ringfrag PRIVATE ringfrag_compare ringfrag_dem ringfrag_common ringfrag_warnings CLI11::CLI11)
if(RINGFRAG_MPI OR RINGFRAG_FEM)
  target_link_libraries(ringfrag PRIVATE MPI::MPI_CXX)
  target_compile_definitions(ringfrag PRIVATE RINGFRAG_HAVE_MPI)
endif()
if(RINGFRAG_FEM)
  target_link_libraries(ringfrag PRIVATE ringfrag_fem)
  target_compile_definitions(ringfrag PRIVATE RINGFRAG_HAVE_FEM)
endif()
