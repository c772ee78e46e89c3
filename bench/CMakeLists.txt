# SPDX-License-Identifier: GPL-3.0-or-later
add_executable(bench_mesh bench_mesh.cpp)
target_link_libraries(bench_mesh PRIVATE ringfrag_common ringfrag_warnings)
add_executable(bench_beam_kernel bench_beam_kernel.cpp)
target_link_libraries(bench_beam_kernel PRIVATE ringfrag_dem ringfrag_warnings)
add_executable(bench_dem bench_dem.cpp)
target_link_libraries(bench_dem PRIVATE ringfrag_dem ringfrag_warnings)
set_target_properties(bench_mesh bench_beam_kernel bench_dem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
