# The readers' fuzz targets (tests/fuzz/fuzz_*.cpp). With -DCRUST_FUZZ=ON (clang; tools/fuzz):
# libFuzzer executables fuzz_<target>, everything built with ASan + UBSan. Otherwise: each
# target linked with replay_main.cpp and run by ctest over its corpus (tests/fuzz/corpus/<target>:
# seeds and every input that once crashed), label unit.
file(GLOB CRUST_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source IN LISTS CRUST_FUZZ_TARGETS)
  get_filename_component(name ${source} NAME_WE)
  string(REPLACE "fuzz_" "" target ${name})
  if(CRUST_FUZZ)
    add_executable(${name} ${source})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    set(name ${name}_replay)
    add_executable(${name} ${source} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    add_test(NAME Fuzz.${target}_corpus COMMAND ${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(Fuzz.${target}_corpus PROPERTIES LABELS unit TIMEOUT 300)
  endif()
  target_compile_options(${name} PRIVATE ${CRUST_WARNINGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src)
  if(target STREQUAL "config" AND CRUST_FUZZ)
    # The loader's own sources, not the pipeline: under ASan the pipeline's CGAL units would
    # take most of an hour to build.
    target_sources(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src/pipeline/config.cpp
                   ${PROJECT_SOURCE_DIR}/src/pipeline/config_declarations.cpp ${PROJECT_SOURCE_DIR}/src/pipeline/job_items.cpp)
    target_include_directories(${name} PRIVATE ${PROJECT_BINARY_DIR}/layer_include/pipeline)
    target_link_libraries(${name} PRIVATE crust_util tomlplusplus::tomlplusplus)
  elseif(target STREQUAL "config")
    target_link_libraries(${name} PRIVATE crust_all)
  else()
    target_link_libraries(${name} PRIVATE crust_io)
  endif()
endforeach()
