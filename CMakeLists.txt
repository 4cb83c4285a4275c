cmake_minimum_required(VERSION 3.22)
project(quadctl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(mujoco REQUIRED)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
# pybind11 from the venv (PyPI, >= 2.12): Debian 12's pybind11 2.10 predates NumPy 2 and its
# Eigen/numpy casters crash against NumPy 2.x arrays.
execute_process(COMMAND ${Python_EXECUTABLE} -m pybind11 --cmakedir
                OUTPUT_VARIABLE QUADCTL_PYBIND11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE
                RESULT_VARIABLE QUADCTL_PYBIND11_RC ERROR_QUIET)
if(QUADCTL_PYBIND11_RC EQUAL 0)
  set(pybind11_DIR ${QUADCTL_PYBIND11_DIR})
endif()
find_package(pybind11 2.12 CONFIG REQUIRED)
find_package(GTest REQUIRED)
find_package(yaml-cpp REQUIRED)

# --- core: the paper's math, no I/O, no allocation after construction -------------------------
file(GLOB QUADCTL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cpp/core/*.cpp)
add_library(quadctl_core STATIC ${QUADCTL_CORE_SOURCES})
target_include_directories(quadctl_core PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
target_link_libraries(quadctl_core PUBLIC Eigen3::Eigen urdfdom::urdfdom_model)

# --- app: configuration (and, later, the executable's loop) -----------------------------------
add_library(quadctl_app STATIC ${CMAKE_SOURCE_DIR}/cpp/app/config.cpp)
target_link_libraries(quadctl_app PUBLIC quadctl_core yaml-cpp)

# --- Python module quadctl._core, written next to the package sources -------------------------
pybind11_add_module(_core ${CMAKE_SOURCE_DIR}/cpp/bindings/core_module.cpp)
target_link_libraries(_core PRIVATE quadctl_app)
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_SOURCE_DIR}/python/quadctl)

# --- benchmarks (print figures; not tests) ----------------------------------------------------
add_executable(bench_core ${CMAKE_SOURCE_DIR}/tools/bench/bench_core.cpp)
target_link_libraries(bench_core PRIVATE quadctl_core)
target_compile_definitions(bench_core PRIVATE QUADCTL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

# --- C++ tests (ctest) ------------------------------------------------------------------------
enable_testing()
file(GLOB QUADCTL_CPP_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/cpp/test_*.cpp)
foreach(src ${QUADCTL_CPP_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE quadctl_app mujoco::mujoco GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE QUADCTL_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME ${name} COMMAND ${name})
endforeach()
