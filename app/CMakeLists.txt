# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(ringfrag main.cpp registry.cpp cmd_mesh.cpp cmd_config.cpp cmd_dem.cpp cmd_sweep.cpp)
target_link_libraries(ringfrag PRIVATE ringfrag_compare ringfrag_dem ringfrag_common ringfrag_warnings CLI11::CLI11)
if(RINGFRAG_FEM)
  target_sources(ringfrag PRIVATE cmd_fem.cpp)
  target_link_libraries(ringfrag PRIVATE ringfrag_fem)
else()
  target_sources(ringfrag PRIVATE cmd_fem_missing.cpp)
endif()
