find_package(GTest REQUIRED)
add_library(dyra_test_support STATIC oracles.cpp slicot_oracle.cpp random_systems.cpp)
target_include_directories(dyra_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
if(DYRA_UNITY_BUILD)
  set_target_properties(dyra_test_support PROPERTIES UNITY_BUILD ON)  # three files, one batch
endif()
target_link_libraries(dyra_test_support PUBLIC dyra GTest::gtest)
if(SLICOT_FOUND)
  target_link_libraries(dyra_test_support PUBLIC SLICOT::SLICOT)
  target_compile_definitions(dyra_test_support PRIVATE DYRA_HAVE_SLICOT)
else()
  message(STATUS "dyra: SLICOT not found: the tests that compare with AB13DD are skipped, and the "
                 "SLICOT benchmarks are not built (Debian: libslicot-dev)")
endif()

set(DYRA_TESTS
  test_state_space
  test_plant
  test_controller
  test_dual_youla
  test_skew_hamiltonian
  test_hessenberg_eigenvalues
  test_hinf
  test_sampling
  test_montecarlo
  test_refine
  test_margin
  test_certify
  test_bracket
  test_local_search
  test_distributed
  test_fields
  test_enum_names
  test_robot
  test_urdf_chain
  test_mjcf_file
  test_discrete
  test_youla_controller
  test_simulation
  test_sampled_parameter
  test_network_parameter
  test_q_study
  test_q_design
  test_design_setup
  test_bounds_setup
  test_request_options
  test_bounds
  test_proven_bounds
  test_allocation
  test_config
  test_generalized_plant
  test_io_text
  test_sweep
  test_cli
  test_cli_sweep
  test_cli_search
  test_cli_mpi
  test_cli_bounds
  test_cli_simulate
  test_cli_files
  test_cli_plant)
foreach(name ${DYRA_TESTS})
  add_executable(${name} ${name}.cpp)
  # White-box tests reach the modules' internal headers (src/<module>/), which are not installed.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE dyra_test_support GTest::gtest_main fmt::fmt)
  target_compile_definitions(${name} PRIVATE
    DYRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DYRA_CLI="$<TARGET_FILE:dyra_cli>")
  add_test(NAME ${name} COMMAND ${name})
endforeach()
# ctest -j starts the costliest tests first once it has timed them; a fresh clone has no timings,
# so the slowest tests (seconds under the sanitizers, 2026-12-23) say so here, and the run does not
# end on one long test left to a single core.
set(DYRA_TEST_COSTS test_hinf 69 test_q_design 57 test_certify 54 test_cli_simulate 53 test_proven_bounds 52
    test_bounds 36 test_cli_sweep 31 test_cli_files 30 test_simulation 29 test_montecarlo 26
    test_generalized_plant 26 test_cli_search 24 test_cli_mpi 21 test_sweep 19 test_bracket 13 test_cli_plant 12)
while(DYRA_TEST_COSTS)
  list(POP_FRONT DYRA_TEST_COSTS name cost)
  set_tests_properties(${name} PROPERTIES COST ${cost})
endwhile()
# The library keeps its optimisation (-O3 in Release, -O1 under the sanitizers), and so do the tests
# that compute their own oracles (test_hinf's references, test_montecarlo's closed forms: at -O0 under
# ASan they ran 540 s and 481 s; test_network_parameter's network passes: 37.7 s at -O0 in Release
# against 2.9 s, 149 s under ASan against 25 s at -O1). The rest only drive the library and read its answers: they compile
# at -O0, 2.8x faster with ASan (test_q_design.cpp 88 s -> 32 s) and up to 3.3x in Release
# (test_cli_simulate.cpp 14.0 s -> 4.2 s, test_q_design.cpp 29.4 s -> 20.9 s).
set(DYRA_ORACLE_HEAVY_TESTS test_state_space test_dual_youla test_skew_hamiltonian test_hessenberg_eigenvalues
    test_hinf test_sampling test_montecarlo test_refine test_margin test_certify test_bracket test_local_search
    test_discrete test_bounds test_proven_bounds test_network_parameter)
foreach(name ${DYRA_TESTS})
  if(NOT name IN_LIST DYRA_ORACLE_HEAVY_TESTS)
    target_compile_options(${name} PRIVATE -O0)
  endif()
endforeach()
# One precompiled GoogleTest, Eigen and fmt per set of compile flags (the optimised tests and the
# -O0 ones), which saves 3 to 7 s of each test's compile time.
if(DYRA_PRECOMPILE_HEADERS)
  set(pch_owner_heavy "")
  set(pch_owner_light "")
  foreach(name ${DYRA_TESTS})
    set(group light)
    if(name IN_LIST DYRA_ORACLE_HEAVY_TESTS)
      set(group heavy)
    endif()
    if(pch_owner_${group} STREQUAL "")
      set(pch_owner_${group} ${name})
      target_precompile_headers(${name} PRIVATE <gtest/gtest.h> ${DYRA_PRECOMPILED})
    else()
      target_precompile_headers(${name} REUSE_FROM ${pch_owner_${group}})
    endif()
  endforeach()
endif()
# The proven bounds' interval kernels are internal to the robot module (src/robot/bounds).
target_include_directories(test_proven_bounds PRIVATE ${DYRA_MPFR_INCLUDE})
target_link_libraries(test_proven_bounds PRIVATE Boost::headers ${DYRA_MPFR_LIBRARY})
# The NLopt wrapper is internal to the search module (src/search), and NLopt a private dependency.
target_link_libraries(test_local_search PRIVATE NLopt::nlopt)
if(DYRA_WITH_MPI)
  target_compile_definitions(test_cli_mpi PRIVATE DYRA_WITH_MPI)
endif()
foreach(name test_cli test_cli_sweep test_cli_search test_cli_mpi test_cli_bounds test_cli_simulate test_cli_files
             test_cli_plant)
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(${name} dyra_cli)
endforeach()

# The package: the core's dependency boundary, the installed package used by examples/consumer, and
# the Debian package. Not in sanitizer or fuzz builds, whose libraries are not for installing.
if(NOT DYRA_SANITIZE AND NOT DYRA_FUZZ)
  get_target_property(eigen_include Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
  list(TRANSFORM DYRA_CORE_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ REGEX "^src/" OUTPUT_VARIABLE core_sources)
  # Every other module's headers, public (include/dyra/<module>/) and internal (src/<module>/).
  add_test(NAME core_boundary COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/core_boundary.sh ${CMAKE_CXX_COMPILER}
           $<TARGET_FILE:dyra_core> ${PROJECT_SOURCE_DIR} ${eigen_include}
           "(include/dyra|src)/(search|robot|io|mpi|cli)/"
           ${core_sources})
  set(consumer_python)
  if(DYRA_PYTHON_MODULE)
    set(consumer_python ${Python_EXECUTABLE})
  endif()
  add_test(NAME package_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/consumer.sh ${PROJECT_BINARY_DIR}
           ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package_consumer ${consumer_python})
  find_package(Python3 COMPONENTS Interpreter QUIET)
  if(Python3_Interpreter_FOUND)
    add_test(NAME models_well_formed COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/package/well_formed_models.py
                                             ${PROJECT_SOURCE_DIR}/models)
  endif()
  add_test(NAME package_deb COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/deb.sh ${PROJECT_BINARY_DIR}
           ${CMAKE_CURRENT_BINARY_DIR}/package_deb)
endif()

# The Python module against the CLI (tests/python/test_dyra.py), from the build tree.
if(DYRA_PYTHON_MODULE)
  add_test(NAME python_module COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_dyra.py)
  set_tests_properties(python_module PROPERTIES ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;DYRA_CLI=$<TARGET_FILE:dyra_cli>;DYRA_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# MuJoCo as a second rigid-body engine for dyra's dynamics (Debian: libmujoco-dev 2.2.2). Found by
# header and library: Debian's mujocoConfig.cmake names /usr/include/libqhull_r, which libmujoco-dev
# does not install.
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  add_executable(test_mujoco_oracle test_mujoco_oracle.cpp)
  target_include_directories(test_mujoco_oracle PRIVATE ${PROJECT_SOURCE_DIR}/src ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(test_mujoco_oracle PRIVATE dyra_test_support GTest::gtest_main fmt::fmt ${MUJOCO_LIBRARY})
  target_compile_definitions(test_mujoco_oracle PRIVATE DYRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_test(NAME test_mujoco_oracle COMMAND test_mujoco_oracle)
else()
  message(STATUS "dyra: MuJoCo not found: the test against its dynamics is skipped (Debian: libmujoco-dev)")
endif()

# Every command in README.md and docs/*.md runs (tests/docs_commands.py): the pages cannot drift.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND AND TARGET dyra_cli AND NOT DYRA_SANITIZE)  # the Release build runs them
  add_test(NAME docs_commands COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs_commands.py)
  set_tests_properties(docs_commands PROPERTIES ENVIRONMENT
    "DYRA_CLI=$<TARGET_FILE:dyra_cli>;DYRA_SOURCE_DIR=${PROJECT_SOURCE_DIR}" TIMEOUT 900)
endif()
