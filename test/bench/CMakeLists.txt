# Benchmarks: not part of CTest. Each *_bench.cc is a Google Benchmark executable.
find_package(benchmark REQUIRED)
file(GLOB atlas_benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${atlas_benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE ATLAS_TEST_DATA_DIR="${ATLAS_TEST_DATA_DIR}")
  atlas_set_warnings(${name})
  # Link what each benchmark needs, declared in <name>.libs (one target per line).
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.libs)
    file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.libs libs)
    target_link_libraries(${name} PRIVATE ${libs})
    # Benchmarks of alignment stages reach the library's private headers, as its tests do.
    if("atlas_alignment" IN_LIST libs)
      target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/alignment/src)
    endif()
  endif()
endforeach()
# The alignment benchmark harness (scenario generator, suite runner, peer) lives beside; test/
# adds it, since the end-to-end tests use it too.
# The load generator: robots, queriers and watchers against a real atlasd.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/load/CMakeLists.txt)
  add_subdirectory(load)
endif()
