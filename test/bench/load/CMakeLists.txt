# atlas_load: the load generator (N robots, M region queriers, W job watchers) against a real
# atlasd on loopback; bounded in time and count. Not part of CTest: it measures.
if(NOT TARGET atlasd OR NOT TARGET atlas_client OR NOT TARGET atlas_atlasd_process)
  return()
endif()
find_package(CLI11 REQUIRED)
add_executable(atlas_load load_main.cc load_clients.cc)
target_link_libraries(atlas_load
  PRIVATE atlas_client atlas_atlasd_process atlas_bench_harness CLI11::CLI11)
target_compile_definitions(atlas_load PRIVATE
  ATLAS_TEST_DATA_DIR="${ATLAS_TEST_DATA_DIR}" ATLASD_PATH="$<TARGET_FILE:atlasd>")
add_dependencies(atlas_load atlasd)
atlas_set_warnings(atlas_load)
