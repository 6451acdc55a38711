cmake_minimum_required(VERSION 3.25)
project(sharpmesh VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Quality conforming Delaunay tetrahedralization of sharp PLCs")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHARPMESH_BUILD_TESTS "Build the doctest unit tests" ON)
option(SHARPMESH_BUILD_TOOLS "Build the sharpmesh tool and benchmarks" ON)
option(SHARPMESH_BUILD_EXAMPLES "Build the example programs (examples/)" ON)
option(SHARPMESH_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(SHARPMESH_SANITIZE "Build everything with AddressSanitizer + UBSan" OFF)
option(SHARPMESH_PYTHON "Build the Python module (tools/python/) where Python 3 and pybind11 are found" ON)

include(GNUInstallDirs)

# One include root for every consumer: `#include "sharpmesh/modules/plc.hpp"`. In the build
# tree it is ${PROJECT_BINARY_DIR}/include, whose `sharpmesh` entry links to the source root;
# installed, it is ${CMAKE_INSTALL_INCLUDEDIR}, holding the public headers only (internal
# ones live in each folder's detail/ and are not installed).
set(SHARPMESH_BUILD_INCLUDE_DIR ${PROJECT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${SHARPMESH_BUILD_INCLUDE_DIR})
if(NOT EXISTS ${SHARPMESH_BUILD_INCLUDE_DIR}/sharpmesh)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR} ${SHARPMESH_BUILD_INCLUDE_DIR}/sharpmesh SYMBOLIC)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(spdlog REQUIRED)

if(SHARPMESH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings for our own targets only.
function(sharpmesh_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# One library per top-level folder: sharpmesh_<folder>, alias sharpmesh::<folder>.
function(sharpmesh_library name)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  file(GLOB _hdr CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.hpp)
  if(NOT _src)
    return()  # a folder without code yet has no library
  endif()
  add_library(sharpmesh_${name} ${_src} ${_hdr})
  add_library(sharpmesh::${name} ALIAS sharpmesh_${name})
  set_target_properties(sharpmesh_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME sharpmesh_${name})
  target_include_directories(sharpmesh_${name} PUBLIC
    $<BUILD_INTERFACE:${SHARPMESH_BUILD_INCLUDE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  sharpmesh_warnings(sharpmesh_${name})
  install(FILES ${_hdr} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/sharpmesh/${name})
  install(TARGETS sharpmesh_${name} EXPORT sharpmeshTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
endfunction()

add_subdirectory(kernels)
add_subdirectory(modules)
add_subdirectory(io)
add_subdirectory(stages)

add_library(sharpmesh INTERFACE)
add_library(sharpmesh::sharpmesh ALIAS sharpmesh)
set_target_properties(sharpmesh PROPERTIES EXPORT_NAME sharpmesh)
foreach(_lib kernels modules io stages)
  if(TARGET sharpmesh_${_lib})
    target_link_libraries(sharpmesh INTERFACE sharpmesh::${_lib})
  endif()
endforeach()
install(TARGETS sharpmesh EXPORT sharpmeshTargets)

if(SHARPMESH_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SHARPMESH_BUILD_TOOLS OR SHARPMESH_BUILD_TESTS)
  add_subdirectory(tools/gen)
endif()
if(SHARPMESH_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(SHARPMESH_PYTHON)
  add_subdirectory(tools/python)
endif()

if(SHARPMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Package export: find_package(sharpmesh) + sharpmesh::sharpmesh.
include(CMakePackageConfigHelpers)
install(EXPORT sharpmeshTargets NAMESPACE sharpmesh::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sharpmesh)
configure_package_config_file(cmake/sharpmeshConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/sharpmeshConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sharpmesh)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sharpmeshConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sharpmeshConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sharpmeshConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sharpmesh)
