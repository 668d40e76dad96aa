# libFuzzer targets for every reader of user files (clang only: -DDYRA_FUZZ=ON with CXX=clang++).
# ./test.sh --fuzz builds them into build-asan (scripts/sanitized_build.sh) and runs each on a copy
# of its seed corpus.
set(DYRA_FUZZ_TARGETS fuzz_config fuzz_delta_file fuzz_robot_toml fuzz_urdf fuzz_trajectory fuzz_q_file
                      fuzz_sweep_csv fuzz_study_file fuzz_design_file fuzz_checkpoint)
foreach(name ${DYRA_FUZZ_TARGETS})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dyra)
  target_compile_definitions(${name} PRIVATE DYRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
