cmake_minimum_required(VERSION 3.16)
project(threedro VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the estimator is useless at -O0 speeds.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The internal libraries also go into the shared public library (libthreedro) and the Python
# module, which export only the public API (include/threedro/, THREEDRO_API).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)
include(GNUInstallDirs)

option(THREEDRO_BUILD_TESTS "Build the unit and integration tests" ON)
option(THREEDRO_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(THREEDRO_BUILD_PYTHON "Build the Python module when pybind11 and Python are found" ON)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
# Debian ships OpenCVConfig.cmake only in the heavy libopencv-dev meta package; the three
# component -dev packages suffice, so fall back to locating them directly.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(NOT OpenCV_FOUND)
  find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  foreach(_m core imgproc imgcodecs)
    find_library(OPENCV_${_m}_LIB opencv_${_m} REQUIRED)
    add_library(opencv_${_m} UNKNOWN IMPORTED)
    set_target_properties(opencv_${_m} PROPERTIES IMPORTED_LOCATION ${OPENCV_${_m}_LIB}
                          INTERFACE_INCLUDE_DIRECTORIES ${OPENCV_INCLUDE_DIR})
  endforeach()
endif()
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Debian 12's libisal-dev (Intel ISA-L) ships no CMake config: locate the header and the library.
find_path(ISAL_INCLUDE_DIR isa-l/igzip_lib.h REQUIRED)
find_library(ISAL_LIBRARY isal REQUIRED)
add_library(isal UNKNOWN IMPORTED)
set_target_properties(isal PROPERTIES IMPORTED_LOCATION ${ISAL_LIBRARY}
                      INTERFACE_INCLUDE_DIRECTORIES ${ISAL_INCLUDE_DIR})
find_package(Threads REQUIRED)
# oneTBB (libtbb-dev) is the one executor of every parallel loop (core/executor.hpp).
find_package(TBB REQUIRED)
# glog and gflags come in through Ceres' imported targets on Debian 12; find them explicitly too.
find_package(gflags REQUIRED)
find_library(GLOG_LIBRARY glog REQUIRED)

set(THREEDRO_WARNINGS -Wall -Wextra)

# AddressSanitizer + UndefinedBehaviorSanitizer over every target (scripts/test.sh builds this into
# build-asan). Any UB report aborts, so a finding fails its test instead of scrolling past.
option(THREEDRO_SANITIZE "Build everything with -fsanitize=address,undefined" OFF)
if(THREEDRO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Each module is one folder globbed into one static library, so adding a file needs no CMake edit.
# threedro_add_module(<target> <folder> [DEPS ...])
function(threedro_add_module target folder)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB _srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(_srcs)
    add_library(${target} STATIC ${_srcs})
    target_include_directories(${target} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                               ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_compile_options(${target} PRIVATE ${THREEDRO_WARNINGS})
    target_link_libraries(${target} PUBLIC ${ARG_DEPS})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}
                               ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_link_libraries(${target} INTERFACE ${ARG_DEPS})
  endif()
endfunction()

threedro_add_module(threedro_core core DEPS Eigen3::Eigen ${GLOG_LIBRARY} gflags Threads::Threads
                    TBB::tbb)
threedro_add_module(threedro_io core/io DEPS threedro_core opencv_core opencv_imgcodecs yaml-cpp
                    isal)
threedro_add_module(threedro_eval core/eval DEPS threedro_io)
threedro_add_module(threedro_radar core/radar DEPS threedro_io opencv_core opencv_imgproc)
threedro_add_module(threedro_sim core/sim DEPS threedro_io threedro_radar)
threedro_add_module(threedro_factors factors DEPS threedro_radar Ceres::ceres)
threedro_add_module(threedro_solvers solvers DEPS threedro_factors threedro_eval)
# The app-level libraries: one run of a sequence (config schema, scan loop, report, display,
# benchmark), and batches of runs.
threedro_add_module(threedro_run apps/run DEPS threedro_solvers threedro_eval yaml-cpp
                    nlohmann_json::nlohmann_json)
threedro_add_module(threedro_batch apps/batch DEPS threedro_run)

# The public API (include/threedro/) as one shared library, libthreedro: it exposes Eigen and the
# standard library only; Ceres, OpenCV and yaml-cpp stay inside.
file(GLOB THREEDRO_API_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/api/*.cpp)
add_library(threedro_api SHARED ${THREEDRO_API_SRCS})
set_target_properties(threedro_api PROPERTIES OUTPUT_NAME threedro EXPORT_NAME threedro
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_compile_options(threedro_api PRIVATE ${THREEDRO_WARNINGS})
target_include_directories(threedro_api PUBLIC
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(threedro_api PUBLIC Eigen3::Eigen
                      PRIVATE threedro_run threedro_sim threedro_solvers threedro_eval)
add_library(threedro::threedro ALIAS threedro_api)

file(GLOB THREEDRO_APP_SRCS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
# `simulate` maps its flags onto the simulator with the public Simulate's own function (compiled
# in here too: the binary does not link libthreedro, docs/api.md).
add_executable(threedro ${THREEDRO_APP_SRCS} apps/api/simulator_config.cpp)
target_compile_options(threedro PRIVATE ${THREEDRO_WARNINGS})
target_link_libraries(threedro PRIVATE threedro_batch threedro_run threedro_solvers threedro_sim threedro_eval threedro_io
                      threedro_core yaml-cpp gflags)
# The exact source revision, recorded beside every run's outputs (batch provenance).
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE THREEDRO_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT THREEDRO_GIT_DESCRIBE)
  set(THREEDRO_GIT_DESCRIBE "unknown")
endif()
target_compile_definitions(threedro PRIVATE
  THREEDRO_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
  THREEDRO_VERSION="${PROJECT_VERSION}"
  THREEDRO_GIT_DESCRIBE="${THREEDRO_GIT_DESCRIBE}")
target_compile_definitions(threedro_api PRIVATE
  THREEDRO_VERSION="${PROJECT_VERSION}"
  THREEDRO_GIT_DESCRIBE="${THREEDRO_GIT_DESCRIBE}")

# Python bindings (apps/python/): the `threedro` module, built when pybind11 (Debian
# pybind11-dev) and the Python headers (python3-dev) are there. Debian's interpreter is preferred:
# it is the one with numpy and matplotlib.
if(THREEDRO_BUILD_PYTHON)
  if(NOT PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(PYTHON_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND)
    pybind11_add_module(threedro_python MODULE NO_EXTRAS apps/python/threedro_module.cpp)
    set_target_properties(threedro_python PROPERTIES OUTPUT_NAME threedro
                          LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python
                          INSTALL_RPATH "$ORIGIN/../..")
    target_compile_options(threedro_python PRIVATE ${THREEDRO_WARNINGS})
    target_link_libraries(threedro_python PRIVATE threedro_api)
    set(THREEDRO_PYTHON_INSTALL_DIR
        "${CMAKE_INSTALL_LIBDIR}/python3.${PYTHON_VERSION_MINOR}/dist-packages" CACHE STRING
        "Where cmake --install puts the threedro Python module")
    install(TARGETS threedro_python LIBRARY DESTINATION ${THREEDRO_PYTHON_INSTALL_DIR})
  else()
    message(STATUS "threedro: no pybind11 (apt-get install pybind11-dev python3-dev): no Python module")
  endif()
endif()

# cmake --install: the binary, libthreedro with the public headers and a CMake package
# (find_package(threedro) -> threedro::threedro), the data the binary reads (share/threedro) and
# the Python module.
install(TARGETS threedro RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS threedro_api EXPORT threedroTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/threedro DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/config data/reference data/routes
        DESTINATION ${CMAKE_INSTALL_DATADIR}/threedro)
install(PROGRAMS scripts/plot_run.py DESTINATION ${CMAKE_INSTALL_DATADIR}/threedro)
install(EXPORT threedroTargets NAMESPACE threedro::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/threedro)
include(CMakePackageConfigHelpers)
file(WRITE ${CMAKE_BINARY_DIR}/threedroConfig.cmake
     "include(CMakeFindDependencyMacro)\nfind_dependency(Eigen3 NO_MODULE)\n"
     "include(\"\${CMAKE_CURRENT_LIST_DIR}/threedroTargets.cmake\")\n")
write_basic_package_version_file(${CMAKE_BINARY_DIR}/threedroConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/threedroConfig.cmake ${CMAKE_BINARY_DIR}/threedroConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/threedro)
set_target_properties(threedro PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

if(THREEDRO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(THREEDRO_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
