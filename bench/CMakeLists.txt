# Benchmarks run on request (bench/run.sh), never as timed unit tests.
find_package(benchmark REQUIRED)

add_executable(dyra_micro micro.cpp)
target_link_libraries(dyra_micro PRIVATE dyra benchmark::benchmark fmt::fmt)
target_compile_definitions(dyra_micro PRIVATE DYRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET dyra_test_support)
  target_link_libraries(dyra_micro PRIVATE dyra_test_support)
  target_compile_definitions(dyra_micro PRIVATE DYRA_HAVE_TEST_SUPPORT=1)
endif()
if(TARGET dyra_test_support AND SLICOT_FOUND)
  add_executable(compare_slicot compare_slicot.cpp)
  target_link_libraries(compare_slicot PRIVATE dyra dyra_test_support fmt::fmt nlohmann_json::nlohmann_json)
  add_executable(hinf_hard hinf_hard.cpp)
  target_link_libraries(hinf_hard PRIVATE dyra dyra_test_support fmt::fmt nlohmann_json::nlohmann_json)
endif()
# A probe, not a timed benchmark: can one quadratic storage certify many samples? (its header says how).
# Built on request (cmake --build build --target storage_probe): no benchmark or test runs it.
add_executable(storage_probe EXCLUDE_FROM_ALL storage_probe.cpp)
target_link_libraries(storage_probe PRIVATE dyra fmt::fmt)
