cmake_minimum_required(VERSION 3.22)
project(crust VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Warnings for our code. GCC 12 reports a bogus -Wrestrict inside libstdc++ for
# `"literal" + std::string` (GCC bug 105329); it is switched off for that compiler only.
set(CRUST_WARNINGS -Wall -Wextra)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_GREATER_EQUAL 12
   AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  list(APPEND CRUST_WARNINGS -Wno-restrict)
endif()

option(CRUST_BUILD_TESTS "Build the GoogleTest suite" ON)

# --- dependencies (all Debian packages, see tools/setup) --------------------
find_package(TBB CONFIG REQUIRED COMPONENTS tbb tbbmalloc)
find_package(CGAL CONFIG REQUIRED)
include(CGAL_TBB_support)  # defines CGAL::TBB_support (CGAL_LINKED_WITH_TBB)
find_package(Eigen3 CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
# OpenVDB ships a find module (Debian: lib/<multiarch>/cmake/OpenVDB); it also carries its own
# FindTBB, so it is added to the module path only after TBB has been found through its config.
set(CRUST_OPENVDB_HINTS)
foreach(prefix IN LISTS CMAKE_PREFIX_PATH CMAKE_SYSTEM_PREFIX_PATH)
  list(APPEND CRUST_OPENVDB_HINTS ${prefix}/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB
                                  ${prefix}/lib/cmake/OpenVDB ${prefix}/lib64/cmake/OpenVDB)
endforeach()
find_path(CRUST_OPENVDB_MODULE_DIR FindOpenVDB.cmake HINTS ${CRUST_OPENVDB_HINTS} REQUIRED)
list(APPEND CMAKE_MODULE_PATH "${CRUST_OPENVDB_MODULE_DIR}")
find_package(OpenVDB REQUIRED)

# --- the library: every pipeline step --------------------------------------
file(GLOB_RECURSE CRUST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
add_library(crust_core STATIC ${CRUST_SOURCES})
target_include_directories(crust_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                                      PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(crust_core PRIVATE ${CRUST_WARNINGS})
target_link_libraries(crust_core
  PUBLIC spdlog::spdlog TBB::tbb TBB::tbbmalloc
  PRIVATE CGAL::CGAL Eigen3::Eigen tomlplusplus::tomlplusplus draco::draco)
if(TARGET CGAL::TBB_support)
  target_link_libraries(crust_core PRIVATE CGAL::TBB_support)
endif()
target_link_libraries(crust_core PRIVATE OpenVDB::openvdb)

# --- the command line -------------------------------------------------------
file(GLOB CRUST_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/crust/*.cpp)
add_executable(crust ${CRUST_CLI_SOURCES})
target_compile_options(crust PRIVATE ${CRUST_WARNINGS})
target_link_libraries(crust PRIVATE crust_core CLI11::CLI11)

# --- the peers of the comparison (tools/compare/run) ---------------------------
option(CRUST_BUILD_COMPARE "Build the CGAL peer runners of tools/compare" ON)
if(CRUST_BUILD_COMPARE)
  include(CGAL_Eigen3_support)
  add_subdirectory(tools/compare)
endif()

# --- tests -------------------------------------------------------------------
if(CRUST_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
