# atlas_client: typed client over the gRPC stub, CLI subcommands, Graphviz rendering; atlasctl.
# The offline align / merge subcommands use the alignment facade headers only.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(PNG REQUIRED)
# libcrypto: random bytes and SHA-256 for `atlasctl token new`.
find_package(OpenSSL REQUIRED)
pkg_check_modules(GVC REQUIRED IMPORTED_TARGET libgvc libcgraph)

file(GLOB atlas_client_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(REMOVE_ITEM atlas_client_srcs ${CMAKE_CURRENT_SOURCE_DIR}/src/atlasctl_main.cc)
if(NOT atlas_client_srcs)
  message(STATUS "atlas_client: no sources yet")
  return()
endif()
add_library(atlas_client STATIC ${atlas_client_srcs})
target_include_directories(atlas_client
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(atlas_client
  PUBLIC atlas_proto atlas_alignment
  PRIVATE CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::GVC PNG::PNG OpenSSL::Crypto)
target_compile_definitions(atlas_client PRIVATE ATLAS_VERSION="${PROJECT_VERSION}")
atlas_set_warnings(atlas_client)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/atlasctl_main.cc)
  add_executable(atlasctl src/atlasctl_main.cc)
  target_link_libraries(atlasctl PRIVATE atlas_client CLI11::CLI11)
  target_compile_definitions(atlasctl PRIVATE ATLAS_VERSION="${PROJECT_VERSION}")
  atlas_set_warnings(atlasctl)
endif()
