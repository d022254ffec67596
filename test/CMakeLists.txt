find_package(GTest REQUIRED)
include(GoogleTest)

# Real fixtures (test/data) and the binaries under test are passed to tests by definitions.
set(ATLAS_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# Writes a throw-away CA and certificates signed by it (server, client) for the TLS tests.
set(ATLAS_MAKE_TEST_CERTS ${CMAKE_CURRENT_SOURCE_DIR}/make_test_certs.sh)

# atlas_add_test(name SOURCES ... LIBS ... [TIMEOUT s] [LABELS ...] [POSTGRES]): one GoogleTest
# executable, registered with CTest (LABELS lets `ctest -L` / `-LE` pick or skip, e.g. "long").
# POSTGRES: the tests named */Postgres* share one PostgreSQL server per process (test/pg), so
# they run as one CTest entry, name.Postgres, instead of one process (and server) per test.
function(atlas_add_test name)
  cmake_parse_arguments(ARG "POSTGRES" "TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE ATLAS_TEST_DATA_DIR="${ATLAS_TEST_DATA_DIR}")
  atlas_set_warnings(${name})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set(properties TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND properties LABELS "${ARG_LABELS}")
  endif()
  if(ARG_POSTGRES)
    gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
      TEST_FILTER "-*Postgres*" PROPERTIES ${properties})
    add_test(NAME ${name}.Postgres COMMAND ${name} --gtest_filter=*Postgres*)
    set_tests_properties(${name}.Postgres PROPERTIES ${properties})
  else()
    gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60
      PROPERTIES ${properties})
  endif()
endfunction()

# The scenario harness (real maps cut with known truth) serves the alignment benchmark and the
# server's end-to-end tests, so it is built with the tests.
add_subdirectory(bench/harness)

foreach(dir common pg alignment storage server client integration)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(ATLAS_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
