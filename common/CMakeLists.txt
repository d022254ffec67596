# atlas_common: small text helpers shared by the server and the client (no dependencies).
add_library(atlas_common STATIC src/printable.cc)
target_include_directories(atlas_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
atlas_set_warnings(atlas_common)
