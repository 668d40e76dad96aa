# A program outside dyra's tree that uses the installed package:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<dyra's install prefix>
# A C++-only project that asks for the whole package (find_package without COMPONENTS, which a
# static build resolves down to MPI); elbow_gamma links dyra::core alone, so it also shows what the
# core needs: Eigen and nothing else. elbow_gamma_all links every module (dyra::dyra).
# -DDYRA_CONSUMER_COMPONENTS=core asks for the core only.
cmake_minimum_required(VERSION 3.20)
project(dyra_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(DYRA_CONSUMER_COMPONENTS "" CACHE STRING "dyra components to find (empty: all of them)")
if(DYRA_CONSUMER_COMPONENTS)
  find_package(dyra 0.1 REQUIRED COMPONENTS ${DYRA_CONSUMER_COMPONENTS})
else()
  find_package(dyra 0.1 REQUIRED)
endif()
add_library(elbow_gamma_objects OBJECT elbow_gamma.cpp)
target_link_libraries(elbow_gamma_objects PRIVATE dyra::core)
add_executable(elbow_gamma $<TARGET_OBJECTS:elbow_gamma_objects>)
target_link_libraries(elbow_gamma PRIVATE dyra::core)
if(NOT DYRA_CONSUMER_COMPONENTS)  # dyra::dyra needs every module's dependencies found
  add_executable(elbow_gamma_all $<TARGET_OBJECTS:elbow_gamma_objects>)
  target_link_libraries(elbow_gamma_all PRIVATE dyra::dyra)
endif()
