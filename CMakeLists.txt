cmake_minimum_required(VERSION 3.20)
project(dyra VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

include(GNUInstallDirs)
option(DYRA_BUILD_TESTS "Build the unit tests" ON)
# Benchmarks are built on request (bench/run.sh; ./test.sh and ./run.sh bench turn them on).
option(DYRA_BUILD_BENCH "Build the benchmarks" OFF)
# Static by default: built as shared, position-independent libraries the H-infinity norm is 20-30 %
# slower (bench/dyra_micro BM_HinfNorm). The installed package finds a static module's private
# dependencies for the program that links it.
option(BUILD_SHARED_LIBS "Build the dyra modules as shared libraries" OFF)
option(DYRA_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
# MPI (process-level parallelism for sweeps and gamma): on when an MPI implementation is found.
find_package(MPI COMPONENTS C QUIET)
option(DYRA_WITH_MPI "Build the MPI layer (mpirun -np K dyra sweep/gamma)" ${MPI_C_FOUND})

option(DYRA_FUZZ "Build the libFuzzer targets in fuzz/ (clang; ASan/UBSan, coverage in the readers)" OFF)

# The Python module (python/): built when pybind11 and numpy are found (not in sanitizer or fuzz
# builds, whose libraries Python cannot load). It links the modules into a shared object, so they are
# then compiled position-independent.
option(DYRA_BUILD_PYTHON "Build the dyra Python module when pybind11 and numpy are found" ON)
set(DYRA_PYTHON_MODULE OFF)
if(DYRA_BUILD_PYTHON AND NOT DYRA_SANITIZE AND NOT DYRA_FUZZ)
  # Debian's pybind11 and numpy are built for Debian's interpreter, which a pyenv or venv earlier in
  # PATH would hide; -DPython_EXECUTABLE=... chooses another.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the dyra module is built for")
  endif()
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module NumPy QUIET)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(Python_FOUND AND Python_NumPy_FOUND AND pybind11_FOUND)
    set(DYRA_PYTHON_MODULE ON)
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
    message(STATUS "dyra: Python module on (${Python_EXECUTABLE}, pybind11 ${pybind11_VERSION})")
  else()
    message(STATUS "dyra: Python module off: needs pybind11 and numpy for ${Python_EXECUTABLE} "
                   "(Debian: pybind11-dev python3-numpy)")
  endif()
endif()

if(DYRA_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "DYRA_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
endif()
if(DYRA_SANITIZE OR DYRA_FUZZ)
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
# used: its Debian package pulls in ROS (98 packages); the URDF-to-chain step is in urdf_file.cpp.
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
# MuJoCo (Debian: libmujoco-dev 2.2.2): MJCF models through its own compiler, and the second engine.
# Found by header and library: Debian's mujocoConfig.cmake names /usr/include/libqhull_r, which
# libmujoco-dev does not install.
find_path(DYRA_MUJOCO_INCLUDE mujoco/mujoco.h REQUIRED)
find_library(DYRA_MUJOCO_LIBRARY mujoco REQUIRED)

# Version string recorded in every output: project version plus git revision, refreshed at every build.
set(DYRA_VERSION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/version.cpp)
add_custom_target(dyra_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/cmake/version.cpp.in
          -DOUT=${DYRA_VERSION_CPP} -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${DYRA_VERSION_CPP}
  COMMENT "dyra: version string")

# The library, in modules that a program links one by one (README, "Layout"):
#   dyra_core    S(Delta), H-infinity, the sampler, Monte Carlo, simulation, K(Q)   Eigen, TBB, Random123, Boost
#   dyra_search  refine, certify, margin, sweep                                    + NLopt
#   dyra_robot   rigid-body models, bounds from them, the inner loops, Q studies, Q design + KDL, NLopt, MuJoCo
#   dyra_io      configs, model and result files, CSV, plots, the sweep into a file + toml++, urdfdom, MuJoCo
#   dyra_mpi     process-level parallelism                                          + MPI (when on)
# fmt is a private dependency of every module (error messages); consumers need only Eigen.
set(DYRA_MODULES core search robot io mpi)
set(DYRA_CORE_SOURCES
  src/core/state_space.cpp src/core/core_names.cpp src/core/uncertainty.cpp src/core/plant.cpp src/core/controller.cpp
  src/core/dual_youla.cpp src/core/hinf.cpp src/core/sampling.cpp src/core/sample.cpp src/core/delta_evaluation.cpp
  src/core/montecarlo.cpp src/core/discrete.cpp src/core/youla_controller.cpp src/core/integrator.cpp
  src/core/simulation.cpp src/core/trajectory.cpp src/core/random_system.cpp src/core/sobol.cpp
  src/core/q_parameterization.cpp src/core/sampled_parameter.cpp src/core/network_parameter.cpp src/core/network_family.cpp src/core/online_learner.cpp
  ${DYRA_VERSION_CPP})
set(DYRA_SEARCH_SOURCES src/search/refine.cpp src/search/margin.cpp src/search/certify.cpp src/search/bracket.cpp
  src/search/sweep.cpp src/search/search_names.cpp)
set(DYRA_PROVEN_SOURCES src/robot/bounds/interval.cpp src/robot/bounds/chain_dynamics.cpp
  src/robot/bounds/interval_matrix.cpp src/robot/bounds/affine_matrix.cpp src/robot/bounds/state_box_bound.cpp
  src/robot/bounds/joint_box_bound.cpp src/robot/bounds/proven_bounds.cpp src/robot/bounds/third_order_mass.cpp)
set(DYRA_ROBOT_SOURCES src/robot/robot.cpp src/robot/bounds.cpp src/robot/bounds/global_search.cpp
  src/robot/bounds/affine_majorant.cpp ${DYRA_PROVEN_SOURCES} src/robot/inner_loop.cpp src/robot/robot_plant.cpp
  src/robot/robot_simulation.cpp src/robot/q_study.cpp src/robot/q_design.cpp src/robot/robot_names.cpp
  src/robot/mujoco_model.cpp src/robot/robot_mjcf.cpp src/robot/mujoco_plant.cpp)
set(DYRA_IO_SOURCES
  src/io/config.cpp src/io/robot_file.cpp src/io/urdf_file.cpp src/io/model_file_checks.cpp src/io/delta_file.cpp
  src/io/csv.cpp src/io/sweep_csv.cpp
  src/io/plot.cpp src/io/input_file.cpp src/io/toml_reader.cpp src/io/q_file.cpp src/io/network_file.cpp src/io/estimate_spec.cpp
  src/io/study_file.cpp src/io/q_study_csv.cpp src/io/sweep_file.cpp src/io/config_margin.cpp
  src/io/scenario_file.cpp src/io/design_file.cpp src/io/design_setup.cpp src/io/gamma_source.cpp
  src/io/study_setup.cpp src/io/checkpoint_file.cpp src/io/bounds_setup.cpp src/io/simulation_setup.cpp
  src/io/controller_check.cpp src/io/table_csv.cpp src/io/analysis_reports.cpp src/io/io_names.cpp
  src/io/request_options.cpp src/io/bounds_request.cpp src/io/bounds_report.cpp
  src/io/simulation_run.cpp src/io/analysis_requests.cpp src/io/report_json.cpp
  src/io/study_run.cpp src/io/design_run.cpp src/io/analysis_text.cpp
  src/io/config_model.cpp src/io/mjcf_file.cpp)
set(DYRA_MPI_SOURCES src/mpi/distributed.cpp)

foreach(module ${DYRA_MODULES})
  string(TOUPPER ${module} upper)
  add_library(dyra_${module} ${DYRA_${upper}_SOURCES})
  add_library(dyra::${module} ALIAS dyra_${module})
  set_target_properties(dyra_${module} PROPERTIES EXPORT_NAME ${module} VERSION ${PROJECT_VERSION}
                        SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  # src/ holds each module's internal headers (src/<module>/*.hpp): never installed.
  target_include_directories(dyra_${module} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                             $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(dyra_${module} PRIVATE fmt::fmt)
  target_compile_options(dyra_${module} PRIVATE -Wall -Wextra -Wpedantic)
  # -fPIC would otherwise let GCC assume any exported function may be replaced at load time, and stop
  # inlining calls between them within a file (the H-infinity and Monte Carlo loops).
  if((BUILD_SHARED_LIBS OR CMAKE_POSITION_INDEPENDENT_CODE) AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_compile_options(dyra_${module} PRIVATE -fno-semantic-interposition)
  endif()
endforeach()
# Unity batches: the files of one module share Eigen's products, assignments and decompositions
# (instantiated and optimized once per batch instead of once per file) and CLI11's and JSON's
# templates in the CLI: a unity CLI compiles in half its files' time. Batches of a few files keep
# both cores busy. -DDYRA_UNITY_BUILD=OFF builds file by file; sources are written to allow both.
option(DYRA_UNITY_BUILD "Compile each module in unity batches" ON)
if(DYRA_UNITY_BUILD)
  foreach(module ${DYRA_MODULES})
    set_target_properties(dyra_${module} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)
  endforeach()
endif()
# Eigen and fmt take a third of a typical file's compile time; each module parses them once
# (CI builds the tree twice). Build-only: nothing of it is installed or seen by consumers.
option(DYRA_PRECOMPILE_HEADERS "Precompile Eigen and fmt once per target" ON)
set(DYRA_PRECOMPILED <Eigen/Dense> <Eigen/Eigenvalues> <fmt/format.h> <string> <vector>)
if(DYRA_PRECOMPILE_HEADERS)
  foreach(module core search robot io)  # dyra_mpi is one file: nothing to share
    target_precompile_headers(dyra_${module} PRIVATE ${DYRA_PRECOMPILED})
  endforeach()
endif()
# The fuzzers' coverage counters go where their inputs branch: the readers and the robot models
# they build. The numeric modules stay without them, as the sanitizer tests run those for minutes.
if(DYRA_FUZZ)
  target_compile_options(dyra_io PRIVATE -fsanitize=fuzzer-no-link)
  target_compile_options(dyra_robot PRIVATE -fsanitize=fuzzer-no-link)
endif()
add_dependencies(dyra_core dyra_version)
# Boost (header-only): Boost.Random's Sobol directions in the core, Boost.Interval in the robot module.
find_package(Boost 1.70 REQUIRED)
target_link_libraries(dyra_core PUBLIC Eigen3::Eigen PRIVATE TBB::tbb Random123::Random123 Boost::headers)
target_link_libraries(dyra_search PUBLIC dyra_core PRIVATE TBB::tbb NLopt::nlopt)
target_link_libraries(dyra_robot PUBLIC dyra_core PRIVATE TBB::tbb NLopt::nlopt ${orocos_kdl_LIBRARIES})
target_include_directories(dyra_robot PRIVATE ${orocos_kdl_INCLUDE_DIRS})
# The proven bounds: Boost.Interval (header-only) and MPFR's correctly rounded sin/cos.
find_library(DYRA_MPFR_LIBRARY mpfr REQUIRED)
find_path(DYRA_MPFR_INCLUDE mpfr.h REQUIRED)
target_include_directories(dyra_robot PRIVATE ${DYRA_MPFR_INCLUDE})
target_link_libraries(dyra_robot PRIVATE Boost::headers ${DYRA_MPFR_LIBRARY} ${DYRA_MUJOCO_LIBRARY})
target_include_directories(dyra_robot PRIVATE ${DYRA_MUJOCO_INCLUDE})
target_link_libraries(dyra_io PUBLIC dyra_core dyra_search dyra_robot dyra_mpi
                      PRIVATE tomlplusplus::tomlplusplus ${urdfdom_LIBRARIES} console_bridge)
target_include_directories(dyra_io PRIVATE ${urdfdom_INCLUDE_DIRS} ${DYRA_MUJOCO_INCLUDE})
target_link_libraries(dyra_io PRIVATE ${DYRA_MUJOCO_LIBRARY})
target_link_libraries(dyra_mpi PUBLIC dyra_core)
if(DYRA_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  target_link_libraries(dyra_mpi PRIVATE MPI::MPI_C)
  set(DYRA_MPI_C_LIBRARIES ${MPI_C_LIBRARIES})  # for dyraConfig.cmake in C++-only consumers
  target_compile_definitions(dyra_mpi PRIVATE DYRA_WITH_MPI)
  message(STATUS "dyra: MPI layer on (${MPI_C_LIBRARIES})")
else()
  message(STATUS "dyra: MPI layer off")
endif()
# Every module at once, for the CLI, the tests and programs that want all of dyra.
add_library(dyra INTERFACE)
add_library(dyra::dyra ALIAS dyra)
set_target_properties(dyra PROPERTIES EXPORT_NAME dyra)
target_link_libraries(dyra INTERFACE dyra_core dyra_search dyra_robot dyra_io dyra_mpi)

add_executable(dyra_cli src/cli/main.cpp src/cli/gamma_command.cpp src/cli/table_command.cpp src/cli/sweep_command.cpp
               src/cli/plot_command.cpp src/cli/refine_command.cpp src/cli/margin_command.cpp
               src/cli/certify_command.cpp src/cli/bounds_command.cpp src/cli/controller_command.cpp
               src/cli/simulate_command.cpp src/cli/qstudy_command.cpp src/cli/design_command.cpp)
set_target_properties(dyra_cli PROPERTIES OUTPUT_NAME dyra)
if(DYRA_UNITY_BUILD)
  set_target_properties(dyra_cli PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
endif()
target_link_libraries(dyra_cli PRIVATE dyra CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
target_compile_options(dyra_cli PRIVATE -Wall -Wextra)
if(DYRA_PRECOMPILE_HEADERS)
  target_precompile_headers(dyra_cli PRIVATE ${DYRA_PRECOMPILED} <nlohmann/json.hpp>)
endif()
set_target_properties(dyra_cli PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# cmake --install: headers, the modules, the dyra program and a CMake package (find_package(dyra
# COMPONENTS core ...) gives dyra::core, dyra::search, dyra::robot, dyra::io, dyra::mpi, dyra::dyra).
include(CMakePackageConfigHelpers)
install(DIRECTORY include/dyra DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS dyra_core dyra_search dyra_robot dyra_io dyra_mpi dyra EXPORT dyraTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS dyra_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(DYRA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/dyra)
install(EXPORT dyraTargets NAMESPACE dyra:: DESTINATION ${DYRA_CMAKE_DIR})
configure_package_config_file(cmake/dyraConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/dyraConfig.cmake
                              INSTALL_DESTINATION ${DYRA_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/dyraConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/dyraConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/dyraConfigVersion.cmake
              cmake/FindRandom123.cmake DESTINATION ${DYRA_CMAKE_DIR})

# cpack -G DEB: a Debian package of the above; its dependencies come from dpkg-shlibdeps.
set(CPACK_PACKAGE_NAME dyra)
set(CPACK_PACKAGE_VENDOR "dyra developers")
set(CPACK_PACKAGE_CONTACT "dyra developers <dyra@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "double-Youla robustness analyzer for manipulator control loops")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libeigen3-dev")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
include(CPack)

# SLICOT's AB13DD is the tests' and benchmarks' reference H-infinity norm (optional).
if(DYRA_BUILD_TESTS OR DYRA_BUILD_BENCH)
  find_package(SLICOT)
endif()
if(DYRA_PYTHON_MODULE)
  add_subdirectory(python)
endif()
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
