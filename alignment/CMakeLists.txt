# atlas_alignment: octree <-> cloud, filters, keypoints, descriptors, registration, validation,
# octree transform and merge, and the Aligner facade. Links PCL, OctoMap, Eigen, absl only.
find_package(octomap REQUIRED)
find_package(PCL REQUIRED COMPONENTS common kdtree search filters features keypoints
             registration sample_consensus segmentation)
find_package(OpenMP)

# One file per component; the glob keeps parallel work on separate files from colliding here.
file(GLOB atlas_alignment_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cc)
add_library(atlas_alignment STATIC ${atlas_alignment_srcs})
target_include_directories(atlas_alignment
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# PCL stays private: its headers are slow to compile and must not leak into other libraries.
target_include_directories(atlas_alignment SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(atlas_alignment PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(atlas_alignment
  PUBLIC octomap octomath Eigen3::Eigen absl::status absl::statusor Threads::Threads
  PRIVATE ${PCL_LIBRARIES})
if(OpenMP_CXX_FOUND)
  target_link_libraries(atlas_alignment PRIVATE OpenMP::OpenMP_CXX)
endif()
set_target_properties(atlas_alignment PROPERTIES POSITION_INDEPENDENT_CODE ON)
atlas_set_warnings(atlas_alignment)
# The FFTs and spectral products multiply std::complex values that are always finite: without
# the C99 NaN/infinity recovery of every product they run several times faster, and a finite
# product is the same either way. GCC's flag; other compilers (clang for the fuzzers) keep the
# recovery.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-fcx-limited-range ATLAS_HAS_CX_LIMITED_RANGE)
if(ATLAS_HAS_CX_LIMITED_RANGE)
  set_source_files_properties(src/correlation_engine.cc PROPERTIES COMPILE_OPTIONS
                              -fcx-limited-range)
endif()
