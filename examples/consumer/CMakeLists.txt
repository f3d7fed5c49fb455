# A downstream project: builds against an installed amrrt through find_package.
cmake_minimum_required(VERSION 3.16)
project(amrrt_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(amrrt 0.1 REQUIRED)
add_executable(amrrt_consumer main.cpp)
target_link_libraries(amrrt_consumer PRIVATE amrrt::amrrt)
