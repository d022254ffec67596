# Tests of atlas_client and atlasctl. Imported targets are directory-scoped, so the packages the
# tests use directly are found again here.
find_package(nlohmann_json REQUIRED)
find_package(PNG REQUIRED)
find_package(octomap REQUIRED)

if(NOT TARGET atlas_client)
  message(STATUS "test/client: atlas_client not built yet, skipping")
  return()
endif()

atlas_add_test(atlas_client_unit_test
  SOURCES
    matrix_args_test.cc
    params_json_test.cc
    graph_json_test.cc
    graph_render_test.cc
    png_writer_test.cc
    top_down_image_test.cc
    map_server_files_test.cc
    drawing_test.cc
  LIBS atlas_client nlohmann_json::nlohmann_json PNG::PNG)

# A test that runs real binaries as processes: NAME_test.cc with the process runner, and
# <UPPER>_PATH defined for each binary it runs (ATLASCTL_PATH, ATLASD_PATH).
function(atlas_add_process_test name)
  atlas_add_test(${name}
    SOURCES ${name}.cc process_runner.cc
    LIBS nlohmann_json::nlohmann_json Eigen3::Eigen octomap octomath
    TIMEOUT 900)
  foreach(binary ${ARGN})
    string(TOUPPER ${binary} upper)
    target_compile_definitions(${name} PRIVATE ${upper}_PATH="$<TARGET_FILE:${binary}>")
  endforeach()
  add_dependencies(${name} ${ARGN})
endfunction()

if(TARGET atlasctl)
  # The offline align (thesis's own pair, real aligner) and merge subcommands.
  atlas_add_process_test(atlasctl_align_test atlasctl)
  if(TARGET atlasd)
    # End to end: a real atlasd on 127.0.0.1:0 driven by the real atlasctl binary.
    atlas_add_process_test(atlasctl_e2e_test atlasctl atlasd)
    # Tokens from `atlasctl token new`, robot and admin rights, TLS through atlasctl.
    atlas_add_process_test(atlasctl_auth_test atlasctl atlasd)
    target_compile_definitions(atlasctl_auth_test
      PRIVATE ATLAS_MAKE_TEST_CERTS="${ATLAS_MAKE_TEST_CERTS}")
    # The admin subcommands (edges, link, anchor, realign) against a real atlasd.
    atlas_add_process_test(atlasctl_admin_test atlasctl atlasd)
    # atlasctl backup during an upload, restored on a second atlasd; admin only.
    atlas_add_process_test(atlasctl_backup_test atlasctl atlasd)
    # atlasctl grid (map_server PGM + YAML, PNG) and render against a real atlasd.
    atlas_add_process_test(atlasctl_grid_test atlasctl atlasd)
    target_link_libraries(atlasctl_grid_test PRIVATE PNG::PNG)
  endif()
endif()

# atlasctl render's picture on real maps from a real in-process atlasd (the server tests'
# fixture).
if(TARGET atlas_server)
  atlas_add_test(atlas_client_render_test
    SOURCES grid_render_test.cc
    LIBS atlas_client atlas_server PNG::PNG)
  target_include_directories(atlas_client_render_test PRIVATE ${PROJECT_SOURCE_DIR}/test/server)
endif()
