# The peers of tools/compare/run: small runners around CGAL's reconstructors, reading the
# same point files as crust (its readers) and writing PLY (its writer).
# compare_simplify: CGAL's edge collapse, for the clean family of the noise benchmark.
foreach(peer afsr scale_space poisson delaunay simplify)
  add_executable(compare_${peer} ${peer}.cpp)
  target_link_libraries(compare_${peer} PRIVATE crust_all CGAL::CGAL Eigen3::Eigen)
  if(TARGET CGAL::Eigen3_support)
    target_link_libraries(compare_${peer} PRIVATE CGAL::Eigen3_support)
  endif()
  set_target_properties(compare_${peer} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
endforeach()
