# End-to-end: the real atlasd binary on 127.0.0.1:0 with a temporary database, driven over gRPC.
if(NOT TARGET atlasd)
  return()
endif()

# Starting and stopping a real atlasd, shared by these tests and the load generator.
add_library(atlas_atlasd_process STATIC atlasd_process.cc)
target_include_directories(atlas_atlasd_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
atlas_set_warnings(atlas_atlasd_process)

# A fresh atlas on SQLite or on the binary's own PostgreSQL server, and the atlasd flags for it.
add_library(atlas_test_backend STATIC atlas_backend.cc)
target_include_directories(atlas_test_backend PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(atlas_test_backend PUBLIC atlas_test_pg GTest::gtest)
atlas_set_warnings(atlas_test_backend)

atlas_add_test(test_integration
  SOURCES atlasd_integration_test.cc atlasd_backup_crash_test.cc
  LIBS atlas_atlasd_process atlas_server atlas_storage atlas_alignment)
target_compile_definitions(test_integration PRIVATE ATLASD_PATH="$<TARGET_FILE:atlasd>")
add_dependencies(test_integration atlasd)

# SIGKILL at random moments during uploads, ten restarts, on SQLite (the file checked with SQLite
# itself) and on PostgreSQL.
find_package(SQLite3 REQUIRED)
if(TARGET atlas_client)
  atlas_add_test(test_crash_safety
    SOURCES crash_safety_test.cc
    LIBS atlas_atlasd_process atlas_test_backend atlas_client atlas_storage SQLite::SQLite3
    TIMEOUT 900
    POSTGRES)
  target_compile_definitions(test_crash_safety PRIVATE ATLASD_PATH="$<TARGET_FILE:atlasd>")
  add_dependencies(test_crash_safety atlasd)

  # Talking to atlasd as robots do (upload cut submaps, follow jobs, read poses and regions), and
  # the shared end-to-end scenario, the benchmarks' in-process atlasd: used by the alignment tests
  # below and test/bench.
  add_library(atlas_e2e_support STATIC
    atlas_session.cc bench_atlasd.cc e2e_scenario.cc pose_graph_scenario.cc)
  target_include_directories(atlas_e2e_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(atlas_e2e_support
    PUBLIC atlas_atlasd_process atlas_client atlas_server atlas_bench_harness atlas_proto)
  atlas_set_warnings(atlas_e2e_support)

  # Pose-graph optimisation on an atlas cut from one real map (no daemon: storage, model, solver).
  atlas_add_test(test_pose_graph
    SOURCES pose_graph_test.cc
    LIBS atlas_e2e_support)

  # The real atlasd on a PostgreSQL atlas of its own server: upload, list, region, restart.
  atlas_add_test(test_atlasd_postgres
    SOURCES atlasd_postgres_test.cc
    LIBS atlas_e2e_support atlas_test_backend
    POSTGRES)
  target_compile_definitions(test_atlasd_postgres PRIVATE ATLASD_PATH="$<TARGET_FILE:atlasd>")
  add_dependencies(test_atlasd_postgres atlasd)

  # Several atlasd nodes on one PostgreSQL atlas: the same atlas as one node, a killed node's
  # job finished by another, an idle node taking a busy one's queued jobs, a restarted node
  # joining again.
  atlas_add_test(test_atlasd_nodes
    SOURCES atlasd_nodes_test.cc
    LIBS atlas_e2e_support atlas_test_backend
    TIMEOUT 900
    POSTGRES)
  target_compile_definitions(test_atlasd_nodes PRIVATE ATLASD_PATH="$<TARGET_FILE:atlasd>")
  add_dependencies(test_atlasd_nodes atlasd)

  # Robots that never met, aligned by the server (each scenario on PostgreSQL too): minutes
  # of alignment, labelled "long".
  atlas_add_test(test_e2e_alignment
    SOURCES atlas_e2e_test.cc
    LIBS atlas_e2e_support atlas_test_backend
    TIMEOUT 900
    LABELS long
    POSTGRES)
  target_compile_definitions(test_e2e_alignment PRIVATE ATLASD_PATH="$<TARGET_FILE:atlasd>")
  add_dependencies(test_e2e_alignment atlasd)
endif()
