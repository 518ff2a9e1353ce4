find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

file(GLOB_RECURSE CRUST_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(crust_tests ${CRUST_TEST_SOURCES})
target_include_directories(crust_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
target_compile_options(crust_tests PRIVATE ${CRUST_WARNINGS})
target_link_libraries(crust_tests PRIVATE crust_core GTest::gtest GTest::gtest_main)
# Paths the tests need: the CLI binary and the extracted CGAL example data.
target_compile_definitions(crust_tests PRIVATE
  CRUST_CLI_PATH="$<TARGET_FILE:crust>"
  CRUST_TEST_DATA_DIR="${PROJECT_BINARY_DIR}/testdata"
  CRUST_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
  CRUST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(crust_tests crust)
if(CRUST_BUILD_COMPARE)  # the peer runners of tools/compare, tested in tests/compare
  target_compile_definitions(crust_tests PRIVATE CRUST_COMPARE_DIR="${PROJECT_BINARY_DIR}")
  add_dependencies(crust_tests compare_afsr compare_scale_space compare_poisson)
endif()
gtest_discover_tests(crust_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
