cmake_minimum_required(VERSION 3.20)
project(dyra VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(DYRA_BUILD_TESTS "Build the unit tests" ON)
option(DYRA_BUILD_BENCH "Build the benchmarks" ON)
option(DYRA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# MPI (process-level parallelism for sweeps and gamma): on when an MPI implementation is found.
find_package(MPI COMPONENTS C QUIET)
option(DYRA_WITH_MPI "Build the MPI layer (mpirun -np K dyra sweep/gamma)" ${MPI_C_FOUND})
option(DYRA_WITH_SUITESPARSE "Link SuiteSparse (no module uses it yet; see README)" OFF)

option(DYRA_FUZZ "Build the libFuzzer targets in fuzz/ (clang; instruments the library with ASan/UBSan)" OFF)

if(DYRA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "DYRA_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DYRA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(Random123 REQUIRED)
# Robot models: Orocos KDL for the rigid-body dynamics, urdfdom to read URDF. kdl_parser is not
# used: its Debian package pulls in ROS (98 packages); the URDF-to-chain step is in robot_file.cpp.
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
if(DYRA_WITH_SUITESPARSE)
  find_package(SuiteSparse REQUIRED)
endif()

# Version string recorded in every output: project version plus git revision, refreshed at every build.
set(DYRA_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(dyra_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/cmake/version.cpp.in
          -DOUT=${DYRA_VERSION_CPP} -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${DYRA_VERSION_CPP}
  COMMENT "dyra: version string")

add_library(dyra
  src/state_space.cpp
  src/enum_names.cpp
  src/plant.cpp
  src/controller.cpp
  src/dual_youla.cpp
  src/hamiltonian.cpp
  src/hinf.cpp
  src/sampling.cpp
  src/montecarlo.cpp
  src/refine.cpp
  src/certify.cpp
  src/distributed.cpp
  src/sweep.cpp
  src/robot.cpp
  src/bounds.cpp
  src/discrete.cpp
  src/youla_controller.cpp
  src/integrator.cpp
  src/inner_loop.cpp
  src/simulation.cpp
  src/robot_plant.cpp
  src/robot_simulation.cpp
  src/random_system.cpp
  src/q_study.cpp
  src/io/config.cpp
  src/io/robot_file.cpp
  src/io/delta_file.cpp
  src/io/csv.cpp
  src/io/sweep_csv.cpp
  src/io/plot.cpp
  src/io/input_file.cpp
  src/io/toml_reader.cpp
  src/io/q_file.cpp
  src/io/estimate_spec.cpp
  src/io/study_file.cpp
  src/io/q_study_csv.cpp
  ${DYRA_VERSION_CPP})
add_dependencies(dyra dyra_version)
target_include_directories(dyra PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(dyra PUBLIC Eigen3::Eigen PRIVATE TBB::tbb Random123::Random123
                      tomlplusplus::tomlplusplus fmt::fmt NLopt::nlopt ${orocos_kdl_LIBRARIES} ${urdfdom_LIBRARIES}
                      console_bridge)
target_include_directories(dyra PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
target_compile_options(dyra PRIVATE -Wall -Wextra -Wpedantic)
if(DYRA_WITH_SUITESPARSE)
  target_link_libraries(dyra PRIVATE SuiteSparse::CHOLMOD)
endif()
if(DYRA_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(dyra PUBLIC MPI::MPI_C)
  target_compile_definitions(dyra PUBLIC DYRA_WITH_MPI)
  message(STATUS "dyra: MPI layer on (${MPI_C_LIBRARIES})")
else()
  message(STATUS "dyra: MPI layer off")
endif()

add_executable(dyra_cli src/cli/main.cpp src/cli/worst_case.cpp src/cli/certify.cpp src/cli/bounds.cpp
               src/cli/controller.cpp src/cli/simulate.cpp src/cli/qstudy.cpp)
set_target_properties(dyra_cli PROPERTIES OUTPUT_NAME dyra)
target_link_libraries(dyra_cli PRIVATE dyra CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
target_compile_options(dyra_cli PRIVATE -Wall -Wextra)

if(DYRA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DYRA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(DYRA_FUZZ)
  add_subdirectory(fuzz)
endif()
