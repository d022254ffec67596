# A throw-away PostgreSQL server for the tests of the PostgreSQL backend (storage, atlasd).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
# The server binaries live outside PATH on Debian (/usr/lib/postgresql/<major>/bin). When they
# are missing the definition is empty and the PostgreSQL tests fail saying what to install.
file(GLOB atlas_pg_bin_hints /usr/lib/postgresql/*/bin)
find_program(ATLAS_PG_CTL pg_ctl HINTS ${atlas_pg_bin_hints})
set(atlas_pg_bindir "")
if(ATLAS_PG_CTL)
  get_filename_component(atlas_pg_bindir ${ATLAS_PG_CTL} DIRECTORY)
else()
  message(WARNING "pg_ctl not found: the PostgreSQL tests will fail (install package postgresql)")
endif()

add_library(atlas_test_pg STATIC pg_test_server.cc)
target_include_directories(atlas_test_pg PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(atlas_test_pg PUBLIC absl::status absl::statusor PkgConfig::LIBPQ)
target_compile_definitions(atlas_test_pg PRIVATE ATLAS_PG_BINDIR="${atlas_pg_bindir}")
atlas_set_warnings(atlas_test_pg)
