find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Three test executables, one ctest label each (tools/test --label LABEL runs one), and a
# fourth, mpi (crust under mpirun, tests/dist), when MPI is found:
#   unit: the algorithms and readers on synthetic data, in-process (the fast ones);
#   cli:  tests that run the crust binary (exit codes, files left, signals, batches);
#   e2e:  whole reconstructions of real scans and the peer runners (skip without the data).
set(CRUST_CLI_TEST_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_malformed_config.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_malformed_ply.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_malformed_text.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/grid/test_disk_grid.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_cli.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_cli_inspect.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_data_safety.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_planted_links.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_hostile_cli.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_changed_input.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_georeferenced_outputs.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_html_report.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_resume.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_disk_full.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_job_batch.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/pipeline/test_workdir.cpp)
set(CRUST_E2E_TEST_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/core/test_real_scans.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/preprocess/test_raw_scans.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/compare/test_peers.cpp)
file(GLOB CRUST_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
list(REMOVE_ITEM CRUST_TEST_SUPPORT_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/support/test_surfaces.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/support/test_test_data.cpp)  # the helpers' own tests (unit)
file(GLOB_RECURSE CRUST_UNIT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB CRUST_FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/*.cpp)  # tests/fuzz/CMakeLists.txt
file(GLOB CRUST_MPI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dist/*.cpp)  # label mpi, below
list(REMOVE_ITEM CRUST_UNIT_TEST_SOURCES ${CRUST_CLI_TEST_SOURCES} ${CRUST_E2E_TEST_SOURCES}
     ${CRUST_TEST_SUPPORT_SOURCES} ${CRUST_FUZZ_SOURCES} ${CRUST_MPI_TEST_SOURCES})

# Shared helpers (synthetic surfaces, test data, running the CLI).
add_library(crust_test_support STATIC ${CRUST_TEST_SUPPORT_SOURCES})
target_include_directories(crust_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_options(crust_test_support PRIVATE ${CRUST_WARNINGS})
target_link_libraries(crust_test_support PUBLIC crust_all GTest::gtest nlohmann_json::nlohmann_json)
# Paths the tests need: the CLI binary and the extracted CGAL example data.
target_compile_definitions(crust_test_support PUBLIC
  CRUST_CLI_PATH="$<TARGET_FILE:crust>"
  CRUST_TEST_DATA_DIR="${PROJECT_BINARY_DIR}/testdata"
  CRUST_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  CRUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(CRUST_BUILD_COMPARE)  # the peer runners of tools/compare, tested in tests/compare
  target_compile_definitions(crust_test_support PUBLIC CRUST_COMPARE_DIR="${PROJECT_BINARY_DIR}")
endif()

function(crust_test_executable name label)
  add_executable(${name} ${ARGN})
  target_compile_options(${name} PRIVATE ${CRUST_WARNINGS})
  target_link_libraries(${name} PRIVATE crust_test_support GTest::gtest_main)
  add_dependencies(${name} crust)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${label})
endfunction()

crust_test_executable(crust_unit_tests unit ${CRUST_UNIT_TEST_SOURCES})
crust_test_executable(crust_cli_tests cli ${CRUST_CLI_TEST_SOURCES})
crust_test_executable(crust_e2e_tests e2e ${CRUST_E2E_TEST_SOURCES})
if(CRUST_BUILD_COMPARE)
  add_dependencies(crust_e2e_tests compare_afsr compare_scale_space compare_poisson)
endif()

# mpi: crust under mpirun (tests/dist), when CMake found MPI and its launcher.
if(CRUST_MPI AND MPIEXEC_EXECUTABLE)
  crust_test_executable(crust_mpi_tests mpi ${CRUST_MPI_TEST_SOURCES})
  target_compile_definitions(crust_mpi_tests PRIVATE CRUST_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# The size rules of docs/DESIGN.md (no file in src/ over 400 lines, no function over 80).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME SourceSizes.NoFileOver400LinesNoFunctionOver80
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_sizes ${PROJECT_SOURCE_DIR})
  set_tests_properties(SourceSizes.NoFileOver400LinesNoFunctionOver80 PROPERTIES LABELS unit)
endif()

# The layer rules of src/layers.txt (every include between layers goes downwards).
if(Python3_Interpreter_FOUND)
  add_test(NAME Layers.EveryIncludeGoesToAnAllowedLayer
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check_layers ${PROJECT_SOURCE_DIR})
  set_tests_properties(Layers.EveryIncludeGoesToAnAllowedLayer PROPERTIES LABELS unit)
endif()

# The HTML report in a real browser (Debian's chromium, driven by playwright-core from npm):
# label browser, skipped (exit 77) when chromium is not installed.
if(TARGET viewer)
  add_test(NAME Browser.DemoReport
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser/browser_report.sh $<TARGET_FILE:crust> ${PROJECT_BINARY_DIR} demo)
  set_tests_properties(Browser.DemoReport PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600)
  add_test(NAME Browser.TilesetReport
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser/browser_report.sh $<TARGET_FILE:crust> ${PROJECT_BINARY_DIR} tileset)
  set_tests_properties(Browser.TilesetReport PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600)
  add_test(NAME Browser.TilesetTileByTile
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser/browser_report.sh $<TARGET_FILE:crust> ${PROJECT_BINARY_DIR} stream)
  set_tests_properties(Browser.TilesetTileByTile PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 600)
  # the viewer's edge analysis (welding, boundary and non-manifold edges, hole loops) in Node
  add_test(NAME Viewer.MeshEdges COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/browser/mesh_edges_test.mjs)
  set_tests_properties(Viewer.MeshEdges PROPERTIES LABELS unit TIMEOUT 120)
endif()
