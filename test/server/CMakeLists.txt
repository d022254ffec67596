# Server tests: units (config, errors, graph, DOT, hint edges, cache, pool, conversions) and
# in-process gRPC tests against a real AtlasServer on 127.0.0.1:0 with a temporary database.
if(NOT TARGET atlas_server)
  return()
endif()

atlas_add_test(test_server_units
  SOURCES
    access_policy_test.cc
    candidates_test.cc
    config_test.cc
    error_mapping_test.cc
    conversions_test.cc
    atlas_view_test.cc
    graph_model_test.cc
    hint_edges_test.cc
    octree_cache_test.cc
    pose_graph_optimizer_test.cc
    prepared_cache_test.cc
    region_budget_test.cc
    worker_pool_test.cc
  LIBS atlas_server atlas_client atlas_common)

atlas_add_test(test_server_grpc
  SOURCES
    server_admin_test.cc
    server_backup_test.cc
    server_bad_input_test.cc
    server_flow_test.cc
    server_grid_test.cc
    server_region_limits_test.cc
    server_limits_test.cc
  LIBS atlas_server)

# `atlasd migrate`: an SQLite atlas copied to PostgreSQL (the test's own server) and back.
atlas_add_test(test_atlas_copy
  SOURCES atlas_copy_test.cc
  LIBS atlas_server atlas_test_pg
  POSTGRES)

# Tokens, roles and TLS over real gRPC, called through atlas_client (which sends tokens and
# speaks TLS). The TLS tests make their certificates with openssl at test time.
if(TARGET atlas_client)
  atlas_add_test(test_server_security
    SOURCES
      server_auth_test.cc
      server_tls_test.cc
    LIBS atlas_server atlas_client)
  target_compile_definitions(test_server_security
    PRIVATE ATLAS_MAKE_TEST_CERTS="${ATLAS_MAKE_TEST_CERTS}")
endif()

# Alignment through the worker pool on real map crops (seconds per pair, so a test of its own).
atlas_add_test(test_server_align
  SOURCES
    job_runner_test.cc
    server_align_test.cc
  LIBS atlas_server)
