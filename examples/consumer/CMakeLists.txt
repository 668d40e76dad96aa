# A program outside dyra's tree that uses the installed package:
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=<dyra's install prefix>
# It links dyra::core alone, so it also shows what the core needs: Eigen and nothing else.
cmake_minimum_required(VERSION 3.20)
project(dyra_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(dyra 0.1 REQUIRED COMPONENTS core)
add_executable(elbow_gamma elbow_gamma.cpp)
target_link_libraries(elbow_gamma PRIVATE dyra::core)
