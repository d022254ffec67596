# The alignment benchmark harness (thesis section 8.8.4, made reusable):
#   atlas_bench_scenarios  cuts scenario pairs out of real maps and writes them with their truth
#   atlas_bench_align      runs the Aligner over a generated suite and scores it
#   atlas_bench_score      scores another runner's raw answers (the Open3D peer's) the same way
# The harness does all file I/O itself; the library only sees octrees in memory.
find_package(nlohmann_json REQUIRED)
find_package(octomap REQUIRED)
find_package(CLI11 REQUIRED)

# Shared code: suite parsing, scenario generation, metrics, octree file I/O; the submap cuts and
# map comparisons of the server's end-to-end tests and benchmark.
add_library(atlas_bench_harness STATIC
  bench_metrics.cc
  bench_octree_io.cc
  bench_report.cc
  bench_scoring.cc
  map_agreement.cc
  scenario.cc
  submap_cuts.cc)
target_include_directories(atlas_bench_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(atlas_bench_harness PUBLIC atlas_alignment nlohmann_json::nlohmann_json)
atlas_set_warnings(atlas_bench_harness)

foreach(tool scenarios score)
  add_executable(atlas_bench_${tool} ${tool}_main.cc)
  target_link_libraries(atlas_bench_${tool} PRIVATE atlas_bench_harness CLI11::CLI11)
  atlas_set_warnings(atlas_bench_${tool})
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/align_main.cc)
  add_executable(atlas_bench_align align_main.cc)
  target_link_libraries(atlas_bench_align PRIVATE atlas_bench_harness CLI11::CLI11)
  atlas_set_warnings(atlas_bench_align)
endif()

# Tests: the metric functions (hand-computed values), and the generator's truth and the scoring
# tool (end to end on a 2-scenario mini suite of geb079 crops). atlas_add_test exists when test/ adds bench.
set(atlas_bench_mini_suite ${CMAKE_CURRENT_SOURCE_DIR}/../suites/mini_test.json)
foreach(name bench_metrics_test bench_generator_test submap_cuts_test fresh_pairs_test)
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cc)
    continue()
  endif()
  if(COMMAND atlas_add_test)
    atlas_add_test(${name} SOURCES ${name}.cc LIBS atlas_bench_harness)
  else()
    find_package(GTest REQUIRED)
    add_executable(${name} ${name}.cc)
    target_link_libraries(${name} PRIVATE atlas_bench_harness GTest::gtest GTest::gtest_main)
    target_compile_definitions(${name}
      PRIVATE ATLAS_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../data")
    atlas_set_warnings(${name})
    add_test(NAME ${name} COMMAND ${name})
  endif()
endforeach()
if(TARGET fresh_pairs_test)
  target_compile_definitions(fresh_pairs_test
    PRIVATE ATLAS_BENCH_SUITES_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../suites")
endif()
if(TARGET bench_generator_test)
  target_compile_definitions(bench_generator_test PRIVATE
    ATLAS_BENCH_SCENARIOS_EXE="$<TARGET_FILE:atlas_bench_scenarios>"
    ATLAS_BENCH_SCORE_EXE="$<TARGET_FILE:atlas_bench_score>"
    ATLAS_BENCH_MINI_SUITE="${atlas_bench_mini_suite}")
  add_dependencies(bench_generator_test atlas_bench_scenarios atlas_bench_score)
endif()
