# atlas_server: config, coordinator, worker pool, jobs, region maps, gRPC services; and atlasd.
# The only library that translates between proto messages, storage records and alignment types.
find_package(Boost REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
# libcrypto for the SHA-256 of bearer tokens (gRPC links OpenSSL already).
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json REQUIRED)
# Ceres for the pose-graph optimisation of the atlas.
find_package(Ceres REQUIRED)

file(GLOB atlas_server_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
list(REMOVE_ITEM atlas_server_srcs ${CMAKE_CURRENT_SOURCE_DIR}/src/atlasd_main.cc)
if(NOT atlas_server_srcs)
  message(STATUS "atlas_server: no sources yet")
  return()
endif()
add_library(atlas_server STATIC ${atlas_server_srcs})
target_include_directories(atlas_server
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# Boost.Asio (worker pool) and spdlog (the logger handed to the server) appear in public headers.
target_link_libraries(atlas_server
  PUBLIC atlas_proto atlas_storage atlas_alignment absl::strings Boost::boost spdlog::spdlog
         Threads::Threads
  PRIVATE atlas_common yaml-cpp CLI11::CLI11 OpenSSL::Crypto nlohmann_json::nlohmann_json
          Ceres::ceres)
target_compile_definitions(atlas_server PRIVATE ATLAS_VERSION="${PROJECT_VERSION}")
atlas_set_warnings(atlas_server)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/atlasd_main.cc)
  add_executable(atlasd src/atlasd_main.cc)
  target_link_libraries(atlasd PRIVATE atlas_server spdlog::spdlog)
  target_compile_definitions(atlasd PRIVATE ATLAS_VERSION="${PROJECT_VERSION}")
  atlas_set_warnings(atlasd)
endif()
