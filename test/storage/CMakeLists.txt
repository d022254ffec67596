# Storage tests: run on ":memory:", on files in a fresh temporary directory per test, and the
# backend-independent ones in a fresh PostgreSQL database per test as well.
if(NOT TARGET atlas_storage)
  return()
endif()
# The tests open the database files directly too (to plant a trigger, a schema version, or to
# read PRAGMAs), so they link SQLite themselves; the imported target is per directory.
find_package(SQLite3 REQUIRED)

atlas_add_test(test_storage
  SOURCES
    storage_test_util.cc
    submaps_test.cc
    edges_jobs_test.cc
    edge_records_test.cc
    commit_edges_test.cc
    delete_pins_jobs_test.cc
    migration_test.cc
    pose_sets_test.cc
    backup_test.cc
    durability_test.cc
    internals_test.cc
    postgres_test.cc
    postgres_leases_test.cc
  LIBS atlas_storage atlas_test_pg SQLite::SQLite3 Threads::Threads GTest::gmock
  POSTGRES)
# internals_test.cc exercises the private RAII helpers (Statement, Transaction, codec);
# migration_test.cc runs the schema scripts by hand.
target_include_directories(test_storage PRIVATE ${PROJECT_SOURCE_DIR}/storage/src)
