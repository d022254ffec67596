# libFuzzer targets for hostile input: octree bytes, upload headers, region queries, the config
# file. Built only with ATLAS_FUZZ=ON and clang (use the `fuzz` preset, which also instruments
# the libraries under test). Each target gets a CTest test that fuzzes it for a bounded time
# from the seed corpus that atlas_fuzz_seeds writes from the real maps of test/data.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ATLAS_FUZZ needs clang (libFuzzer): configure with --preset fuzz")
endif()

set(ATLAS_FUZZ_SECONDS 5 CACHE STRING "Seconds each CTest fuzz run lasts")
set(fuzz_seed_dir ${CMAKE_CURRENT_BINARY_DIR}/seeds)
set(fuzz_corpus_dir ${CMAKE_CURRENT_BINARY_DIR}/corpus)

# Crops of real maps for the seeds and the atlases the targets set up.
add_library(atlas_fuzz_support STATIC fuzz_support.cc)
target_link_libraries(atlas_fuzz_support PUBLIC atlas_alignment)
atlas_set_warnings(atlas_fuzz_support)

add_executable(atlas_fuzz_seeds make_seeds.cc)
target_link_libraries(atlas_fuzz_seeds PRIVATE atlas_fuzz_support atlas_proto)
atlas_set_warnings(atlas_fuzz_seeds)
add_test(NAME fuzz.seeds
  COMMAND atlas_fuzz_seeds ${PROJECT_SOURCE_DIR}/test/data
          ${PROJECT_SOURCE_DIR}/deploy/atlasd.example.yaml ${fuzz_seed_dir} ${fuzz_corpus_dir})
set_tests_properties(fuzz.seeds PROPERTIES FIXTURES_SETUP fuzz_seeds)

add_custom_target(atlas_fuzzers)
add_dependencies(atlas_fuzzers atlas_fuzz_seeds)

# atlas_add_fuzzer(name LIBS ...): fuzz_<name>.cc as a libFuzzer binary plus its bounded run.
function(atlas_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${target}.cc)
  target_link_libraries(${target} PRIVATE atlas_fuzz_support ${ARG_LIBS})
  target_compile_definitions(${target} PRIVATE ATLAS_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/test/data")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  atlas_set_warnings(${target})
  add_dependencies(atlas_fuzzers ${target})
  # -timeout and -rss_limit_mb turn a slow or memory-hungry input into a reported failure.
  add_test(NAME fuzz.${name}
    COMMAND ${target} -max_total_time=${ATLAS_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
            -print_final_stats=1 ${fuzz_corpus_dir}/${name} ${fuzz_seed_dir}/${name})
  set_tests_properties(fuzz.${name} PROPERTIES FIXTURES_REQUIRED fuzz_seeds
    TIMEOUT 300)
endfunction()

atlas_add_fuzzer(octree_decode LIBS atlas_alignment)
atlas_add_fuzzer(upload_header LIBS atlas_server)
atlas_add_fuzzer(region_query LIBS atlas_server)
atlas_add_fuzzer(config LIBS atlas_server)
