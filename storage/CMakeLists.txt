# atlas_storage: the atlas database behind one interface, on SQLite (the default) or PostgreSQL
# through libpq (schema, migrations, records, transactions).
# Links SQLite, libpq, Eigen and absl only: no PCL, no OctoMap, no gRPC.
find_package(SQLite3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)

file(GLOB atlas_storage_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
if(NOT atlas_storage_srcs)
  message(STATUS "atlas_storage: no sources yet")
  return()
endif()
add_library(atlas_storage STATIC ${atlas_storage_srcs})
target_include_directories(atlas_storage
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(atlas_storage
  PUBLIC Eigen3::Eigen absl::status absl::statusor
  PRIVATE SQLite::SQLite3 PkgConfig::LIBPQ)
atlas_set_warnings(atlas_storage)
