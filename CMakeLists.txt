cmake_minimum_required(VERSION 3.16)
project(amrrt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(AMRRT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AMRRT_BUILD_APPS "Build the command-line tools and benchmarks" ON)
option(AMRRT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(AMRRT_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (clang; ASan + UBSan)" OFF)
option(BUILD_SHARED_LIBS "Build libamrrt as a shared library" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PNG REQUIRED)
find_package(Boost 1.74 REQUIRED)
include(amrrtFindOmpl)
include(amrrtCodegen)

# Warnings apply to the project's own code only; dependencies come in as SYSTEM includes.
add_library(amrrt_warnings INTERFACE)
target_compile_options(amrrt_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
# Unity builds (-DCMAKE_UNITY_BUILD=ON, as CI's cold builds use: each bundle parses the headers and
# compiles the inline code of Eigen, OMPL and FCL once for several .cpp files) include each .cpp into
# a bundle file, where GCC takes a class holding an anonymous-namespace type for a header's and warns.
target_compile_options(amrrt_warnings INTERFACE
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<BOOL:$<TARGET_PROPERTY:UNITY_BUILD>>>:-Wno-subobject-linkage>)
if(AMRRT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

if(AMRRT_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)

if(AMRRT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

if(AMRRT_BUILD_APPS OR AMRRT_BUILD_TESTS)  # apps/ holds the tested tool support
  add_subdirectory(apps)
endif()

if(AMRRT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install and package export ---------------------------------------------------------
install(DIRECTORY include/amrrt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS amrrt amrrt_io amrrt_svg EXPORT amrrtTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(AMRRT_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/amrrt)
install(EXPORT amrrtTargets NAMESPACE amrrt:: DESTINATION ${AMRRT_CMAKE_DIR})
configure_package_config_file(cmake/amrrtConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/amrrtConfig.cmake INSTALL_DESTINATION ${AMRRT_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/amrrtConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/amrrtConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/amrrtConfigVersion.cmake
  cmake/amrrtFindOmpl.cmake
  DESTINATION ${AMRRT_CMAKE_DIR})
