find_package(GTest REQUIRED)
find_package(SLICOT REQUIRED)

add_library(dyra_test_support STATIC oracles.cpp slicot_oracle.cpp random_systems.cpp)
target_include_directories(dyra_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dyra_test_support PUBLIC dyra GTest::gtest SLICOT::SLICOT)

set(DYRA_TESTS
  test_state_space
  test_plant
  test_controller
  test_dual_youla
  test_hamiltonian
  test_hinf
  test_sampling
  test_montecarlo
  test_refine
  test_certify
  test_distributed
  test_fields
  test_enum_names
  test_robot
  test_discrete
  test_youla_controller
  test_simulation
  test_q_study
  test_bounds
  test_allocation
  test_config
  test_io_text
  test_sweep
  test_cli
  test_cli_simulate
  test_cli_files)
foreach(name ${DYRA_TESTS})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE dyra_test_support GTest::gtest_main fmt::fmt)
  target_compile_definitions(${name} PRIVATE
    DYRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    DYRA_CLI="$<TARGET_FILE:dyra_cli>")
  add_test(NAME ${name} COMMAND ${name})
endforeach()
foreach(name test_cli test_cli_simulate test_cli_files)
  target_link_libraries(${name} PRIVATE nlohmann_json::nlohmann_json)
  add_dependencies(${name} dyra_cli)
endforeach()
