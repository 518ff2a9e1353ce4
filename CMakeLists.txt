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

# Sanitizer builds (tools/test --sanitize): e.g. -DCRUST_SANITIZE=address,undefined or thread.
# Every error stops the program (-fno-sanitize-recover), so a test that triggers one fails.
set(CRUST_SANITIZE "" CACHE STRING "Sanitizers to build with (address,undefined | thread), empty for none")
# Fuzzing (tools/fuzz): clang's libFuzzer; our code also built with ASan + UBSan.
option(CRUST_FUZZ "Build the readers' libFuzzer targets (clang only)" OFF)
if(CRUST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CRUST_FUZZ needs clang (CXX=clang++), libFuzzer is part of it (Debian: libfuzzer-14-dev)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
  if(NOT CRUST_SANITIZE)
    set(CRUST_SANITIZE address,undefined)
  endif()
endif()
if(CRUST_SANITIZE)
  add_compile_options(-fsanitize=${CRUST_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${CRUST_SANITIZE} -fno-sanitize-recover=all)
endif()

# --- dependencies (all Debian packages, see tools/setup) --------------------
find_package(TBB CONFIG REQUIRED COMPONENTS tbb tbbmalloc)
find_package(CGAL CONFIG REQUIRED)
include(CGAL_TBB_support)  # defines CGAL::TBB_support (CGAL_LINKED_WITH_TBB)
find_package(Eigen3 CONFIG REQUIRED)
find_package(spdlog CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(draco CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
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
# MPI (Debian: libopenmpi-dev, openmpi-bin): one job on many processes (src/dist). Without it
# crust builds and runs as one process.
option(CRUST_MPI "Join MPI jobs (mpirun, srun) when MPI is found" ON)
if(CRUST_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)  # the C interface only (the C++ bindings are deprecated)
  find_package(MPI COMPONENTS CXX)
  if(NOT MPI_CXX_FOUND)
    message(STATUS "MPI not found: crust runs as one process (tools/setup installs libopenmpi-dev)")
    set(CRUST_MPI OFF)
  endif()
endif()

# --- the libraries: one per layer (src/layers.txt) ---------------------------
# Each layer's sources see only the headers of the layers it may use: its include path is a
# farm of links in build/layer_include/<layer> to include/crust/<used> and src/<used>.
file(STRINGS ${PROJECT_SOURCE_DIR}/src/layers.txt CRUST_LAYER_LINES REGEX "^[a-z]+:")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/layers.txt)
set(CRUST_LAYERS)
foreach(line IN LISTS CRUST_LAYER_LINES)
  string(REGEX REPLACE ":.*" "" layer "${line}")
  string(REGEX REPLACE "^[a-z]+:[ ]*" "" uses "${line}")
  separate_arguments(uses)
  list(APPEND CRUST_LAYERS ${layer})
  set(farm ${PROJECT_BINARY_DIR}/layer_include/${layer})
  file(REMOVE_RECURSE ${farm})
  file(MAKE_DIRECTORY ${farm}/crust)
  foreach(visible IN ITEMS ${layer} ${uses})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/crust/${visible} ${farm}/crust/${visible} SYMBOLIC)
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/src/${visible} ${farm}/${visible} SYMBOLIC)
  endforeach()
  file(GLOB_RECURSE layer_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${layer}/*.cpp)
  add_library(crust_${layer} STATIC ${layer_sources})
  target_include_directories(crust_${layer} PRIVATE ${farm})  # no usage requirement: crust_all has the full path
  target_compile_options(crust_${layer} PRIVATE ${CRUST_WARNINGS})
  foreach(used IN LISTS uses)
    target_link_libraries(crust_${layer} PUBLIC crust_${used})
  endforeach()
  target_link_libraries(crust_${layer}
    PUBLIC spdlog::spdlog TBB::tbb TBB::tbbmalloc
    PRIVATE CGAL::CGAL Eigen3::Eigen tomlplusplus::tomlplusplus draco::draco OpenVDB::openvdb
            TinyGLTF::TinyGLTF nlohmann_json::nlohmann_json)
  if(TARGET CGAL::TBB_support)
    target_link_libraries(crust_${layer} PRIVATE CGAL::TBB_support)
  endif()
endforeach()
if(CRUST_MPI)
  target_link_libraries(crust_dist PRIVATE MPI::MPI_CXX)
  target_compile_definitions(crust_dist PRIVATE CRUST_HAVE_MPI=1)
endif()
# Everything, for the command line, the tests and the peer runners (which also see src/).
add_library(crust_all INTERFACE)
target_link_libraries(crust_all INTERFACE crust_pipeline)
target_include_directories(crust_all INTERFACE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)

# --- the HTML report's viewer (src/viewer: three.js and 3d-tiles-renderer from npm) ---------
# One script, build/viewer/crust-report.js, that every report.html inlines (html_report.hpp).
find_program(CRUST_NPM npm)
option(CRUST_VIEWER "Bundle the HTML report's viewer (npm ci into build/viewer, then esbuild)" ON)
set(CRUST_VIEWER_BUNDLE ${PROJECT_BINARY_DIR}/viewer/crust-report.js)
if(CRUST_VIEWER AND CRUST_NPM AND EXISTS ${PROJECT_SOURCE_DIR}/src/viewer/build.sh)
  file(GLOB CRUST_VIEWER_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/viewer/*.js
       ${PROJECT_SOURCE_DIR}/src/viewer/*.mjs ${PROJECT_SOURCE_DIR}/src/viewer/package*.json
       ${PROJECT_SOURCE_DIR}/src/viewer/build.sh)
  add_custom_command(OUTPUT ${CRUST_VIEWER_BUNDLE}
                     COMMAND ${PROJECT_SOURCE_DIR}/src/viewer/build.sh ${PROJECT_BINARY_DIR}/viewer
                     DEPENDS ${CRUST_VIEWER_SOURCES} COMMENT "Bundling the report viewer (src/viewer)")
  add_custom_target(viewer ALL DEPENDS ${CRUST_VIEWER_BUNDLE})
elseif(CRUST_VIEWER)
  message(WARNING "npm not found: HTML reports will have no viewer (tools/setup installs npm)")
endif()
target_compile_definitions(crust_pipeline PRIVATE CRUST_VIEWER_BUNDLE="${CRUST_VIEWER_BUNDLE}")

# --- the command line -------------------------------------------------------
file(GLOB CRUST_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tools/crust/*.cpp)
add_executable(crust ${CRUST_CLI_SOURCES})
target_compile_options(crust PRIVATE ${CRUST_WARNINGS})
target_link_libraries(crust PRIVATE crust_all CLI11::CLI11)
if(TARGET viewer)
  add_dependencies(crust viewer)  # its reports inline the bundle
endif()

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
# The readers' fuzz targets: libFuzzer executables with CRUST_FUZZ, corpus replays under ctest otherwise.
if(CRUST_BUILD_TESTS OR CRUST_FUZZ)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()
