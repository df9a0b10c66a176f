# Google Benchmark micro-benchmarks of the hot kernels: one executable per bench/*.cpp.
file(GLOB _benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${_benches})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${THREEDRO_WARNINGS})
  target_link_libraries(${name} PRIVATE threedro_solvers threedro_sim benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE THREEDRO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
