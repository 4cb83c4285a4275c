cmake_minimum_required(VERSION 3.22)
project(quadctl VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra)
# ccache (Debian's package) when it is installed: every build directory (build/, the sanitizer and
# fuzz builds, pip's) compiles through it, so an object once compiled with the same flags is not
# compiled again on this machine, in another build directory or a fresh clone elsewhere: paths
# under the source directory are hashed relative to it (CCACHE_BASEDIR), the working directory is
# not hashed (CCACHE_NOHASHDIR). The cache is ccache's own (~/.cache/ccache, or CCACHE_DIR), which
# outlives the clone. -DQUADCTL_CCACHE=OFF compiles directly.
option(QUADCTL_CCACHE "compile through ccache when it is installed" ON)
if(QUADCTL_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(QUADCTL_CCACHE_PROGRAM ccache)
  find_program(QUADCTL_ENV_PROGRAM env)
  if(QUADCTL_CCACHE_PROGRAM AND QUADCTL_ENV_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${QUADCTL_ENV_PROGRAM} CCACHE_BASEDIR=${CMAKE_SOURCE_DIR}
        CCACHE_NOHASHDIR=1 ${QUADCTL_CCACHE_PROGRAM})
  endif()
endif()
# Sanitizer builds (tools/sanitizers.sh): -DQUADCTL_SANITIZE=address,undefined or thread; every
# target is instrumented, and a UBSan finding ends the test (no recovery). Allocation counting
# then goes through the sanitizer's allocator (cpp/app/allocation_counter.cpp). Optimisation and
# debug information come with the build type: tools/sanitizers.sh and tools/fuzz.sh build with
# -O1 -g1 (line tables: a report's stack names file and line), half the compile time of -O2 -g.
set(QUADCTL_SANITIZE "" CACHE STRING "sanitizers to build with (-fsanitize=...), empty for none")
if(QUADCTL_SANITIZE)
  add_compile_options(-fsanitize=${QUADCTL_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${QUADCTL_SANITIZE})
  # Not UBSan's vptr check: GCC 12 instruments a call through a pointer to member function (LCM's
  # subscription callbacks, lcm-cpp-impl.hpp) with a null and vptr check of a register that only
  # one branch sets, and reports valid objects (or reads through garbage).
  if(QUADCTL_SANITIZE MATCHES "undefined")
    add_compile_options(-fno-sanitize=vptr)
  endif()
endif()
# The robot build (-DQUADCTL_SIMULATION=OFF, docs/real-robot.md): the executable with go1-low,
# go1-high and config only, for the robot's own computer: no MuJoCo, no emulator, no Python
# module; the same sources and the same controller. `quadctl sim` there says it was built without
# simulation (exit 2). The C++ tests that need MuJoCo are left out (QUADCTL_SIMULATION_TESTS).
option(QUADCTL_SIMULATION "build the MuJoCo backend, quadctl sim and emulate-go1" ON)
option(QUADCTL_PYTHON_MODULE "build the Python module quadctl._core" ON)
if(NOT QUADCTL_SIMULATION)
  set(QUADCTL_PYTHON_MODULE OFF CACHE BOOL "" FORCE)
endif()
option(QUADCTL_BENCHMARKS "build the benchmarks (tools/bench)" ON)
# Fuzzing (tools/fuzz.sh, tests/fuzz/): clang's libFuzzer with ASan + UBSan. Builds the libraries
# the targets need, instrumented for coverage, and the fuzz targets; no executable, module,
# benchmarks or tests. Its own build directory (build-fuzz/), CMAKE_CXX_COMPILER=clang++.
option(QUADCTL_FUZZ "build only the libFuzzer targets of tests/fuzz (clang)" OFF)
if(QUADCTL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "QUADCTL_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  if(QUADCTL_SANITIZE)
    message(FATAL_ERROR "QUADCTL_FUZZ brings its own sanitizers: leave QUADCTL_SANITIZE empty")
  endif()
  set(QUADCTL_PYTHON_MODULE OFF CACHE BOOL "" FORCE)
  set(QUADCTL_BENCHMARKS OFF CACHE BOOL "" FORCE)
  # Every library: coverage for the fuzzer and the sanitizers; the targets link libFuzzer's main.
  # A UBSan finding aborts (a crash the fuzzer reports), as in the sanitizer builds.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
if(QUADCTL_SIMULATION)
  find_package(mujoco REQUIRED)
endif()
if(QUADCTL_PYTHON_MODULE)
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
endif()
if(NOT QUADCTL_FUZZ)
  find_package(GTest REQUIRED)
  find_package(CLI11 2.1 REQUIRED)           # the command line (libcli11-dev)
  find_package(nlohmann_json 3.11 REQUIRED)  # the run summary's JSON (nlohmann-json3-dev)
endif()
find_package(yaml-cpp REQUIRED)

# --- common: small helpers every layer may use (rotations, the clock, ranges, the settings schema) -
add_library(quadctl_common STATIC ${CMAKE_SOURCE_DIR}/cpp/common/rotation.cpp ${CMAKE_SOURCE_DIR}/cpp/common/range.cpp)
target_include_directories(quadctl_common PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
target_link_libraries(quadctl_common PUBLIC Eigen3::Eigen)

# --- core: the paper's math, no I/O, no allocation after construction -------------------------
file(GLOB QUADCTL_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cpp/core/*.cpp)
add_library(quadctl_core STATIC ${QUADCTL_CORE_SOURCES})
target_include_directories(quadctl_core PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
target_link_libraries(quadctl_core PUBLIC Eigen3::Eigen urdfdom::urdfdom_model)

# --- robot: the seams to a robot (RobotBackend: motor commands out, robot state in; the high
# level's twist out, odometry in): what backends, estimators and the controller share ---------------
file(GLOB QUADCTL_ROBOT_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cpp/robot/*.cpp)
add_library(quadctl_robot STATIC ${QUADCTL_ROBOT_SOURCES})
target_link_libraries(quadctl_robot PUBLIC quadctl_core quadctl_common)

# --- control: the controller step (modes, safety, the paper's chain) and the state estimators ------
file(GLOB QUADCTL_CONTROL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cpp/control/*.cpp
     ${CMAKE_SOURCE_DIR}/cpp/estimation/*.cpp)
add_library(quadctl_control STATIC ${QUADCTL_CONTROL_SOURCES})
target_link_libraries(quadctl_control PUBLIC quadctl_robot)

# --- go1: the Go1 wire codec, the SDK-equivalent Safety and the Go1's sensors as a model; sim_world:
# the simulated world's settings. No MuJoCo: the Python module and the config use them -------------
add_library(quadctl_go1 STATIC ${CMAKE_SOURCE_DIR}/cpp/backends/go1/go1_wire.cpp
            ${CMAKE_SOURCE_DIR}/cpp/backends/go1/go1_safety.cpp
            ${CMAKE_SOURCE_DIR}/cpp/backends/go1/go1_sensor_model.cpp)
target_link_libraries(quadctl_go1 PUBLIC quadctl_robot)
add_library(quadctl_sim_world STATIC ${CMAKE_SOURCE_DIR}/cpp/backends/mujoco/sim_world.cpp)
target_include_directories(quadctl_sim_world PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
target_link_libraries(quadctl_sim_world PUBLIC quadctl_common)

# --- app: configuration and the model files (and the executable's loop, below) --------------------
add_library(quadctl_app STATIC ${CMAKE_SOURCE_DIR}/cpp/app/config.cpp ${CMAKE_SOURCE_DIR}/cpp/app/config_reader.cpp
            ${CMAKE_SOURCE_DIR}/cpp/app/config_schema.cpp ${CMAKE_SOURCE_DIR}/cpp/app/path_config.cpp
            ${CMAKE_SOURCE_DIR}/cpp/app/model_file.cpp ${CMAKE_SOURCE_DIR}/cpp/app/input_file.cpp)
target_link_libraries(quadctl_app PUBLIC quadctl_control quadctl_go1 quadctl_sim_world yaml-cpp)

# --- backends: the Go1 over UDP (low and high level); the Go1 in MuJoCo (QUADCTL_SIMULATION) ------
add_library(quadctl_backends STATIC ${CMAKE_SOURCE_DIR}/cpp/backends/go1/go1_udp_link.cpp
            ${CMAKE_SOURCE_DIR}/cpp/backends/go1/go1_low_backend.cpp
            ${CMAKE_SOURCE_DIR}/cpp/backends/go1/go1_high_backend.cpp)
target_link_libraries(quadctl_backends PUBLIC quadctl_go1 quadctl_sim_world)
if(QUADCTL_SIMULATION)
  add_library(quadctl_mujoco STATIC ${CMAKE_SOURCE_DIR}/cpp/backends/mujoco/mujoco_backend.cpp
              ${CMAKE_SOURCE_DIR}/cpp/backends/mujoco/mujoco_world.cpp
              ${CMAKE_SOURCE_DIR}/cpp/backends/mujoco/mujoco_checks.cpp)
  target_link_libraries(quadctl_mujoco PUBLIC quadctl_backends mujoco::mujoco)
endif()

# --- comm: LCM types (generated by lcm-gen at build time) and the LCM threads ---------------------
if(EXISTS ${CMAKE_SOURCE_DIR}/cmake/lcm_types.cmake)
  include(${CMAKE_SOURCE_DIR}/cmake/lcm_types.cmake)
endif()
file(GLOB QUADCTL_COMM_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cpp/comm/*.cpp)
if(QUADCTL_COMM_SOURCES)
  add_library(quadctl_comm STATIC ${QUADCTL_COMM_SOURCES})
  target_include_directories(quadctl_comm PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
  target_link_libraries(quadctl_comm PUBLIC quadctl_control)
  if(TARGET quadctl_lcm_types)
    target_link_libraries(quadctl_comm PUBLIC quadctl_lcm_types)
  endif()
endif()

# --- emulator: the Go1's low-level motor board on UDP, backed by MuJoCo (quadctl emulate-go1) ----
file(GLOB QUADCTL_EMULATOR_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cpp/emulator/*.cpp)
if(QUADCTL_EMULATOR_SOURCES AND TARGET quadctl_mujoco AND TARGET quadctl_comm)
  add_library(quadctl_emulator STATIC ${QUADCTL_EMULATOR_SOURCES})
  target_link_libraries(quadctl_emulator PUBLIC quadctl_mujoco quadctl_comm)
endif()

# --- source_dir(): the repository's path for what runs from the build tree (cpp/app/source_dir.hpp),
# in a generated translation unit of its own: every other object is the same in any clone ------------
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/source_dir.cpp CONTENT
     "#include \"app/source_dir.hpp\"\nconst char* quadctl::source_dir() { return \"${CMAKE_SOURCE_DIR}\"; }\n")
add_library(quadctl_source_dir STATIC ${CMAKE_BINARY_DIR}/source_dir.cpp ${CMAKE_SOURCE_DIR}/cpp/app/data_dir.cpp)
target_include_directories(quadctl_source_dir PUBLIC ${CMAKE_SOURCE_DIR}/cpp)

# --- fuzz targets (QUADCTL_FUZZ): tests/fuzz/fuzz_<decoder>.cpp, nothing else below ------------------
if(QUADCTL_FUZZ)
  file(GLOB QUADCTL_FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_*.cpp)
  foreach(src ${QUADCTL_FUZZ_TARGETS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE quadctl_app quadctl_go1 quadctl_comm quadctl_emulator quadctl_mujoco)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE quadctl_source_dir)
  endforeach()
  return()
endif()

# --- the executable ----------------------------------------------------------------------------
# The allocation counter (it interposes malloc, so it must be linked into each executable that
# counts): compiled once, its object linked into the executable and every C++ test.
add_library(quadctl_allocation_counter OBJECT ${CMAKE_SOURCE_DIR}/cpp/app/allocation_counter.cpp)
target_include_directories(quadctl_allocation_counter PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
if(TARGET quadctl_backends AND TARGET quadctl_comm)
  # the real-time set-up of a run (--rt-priority, --cpu) and quadctl doctor's checks
  add_library(quadctl_system STATIC ${CMAKE_SOURCE_DIR}/cpp/app/real_time.cpp ${CMAKE_SOURCE_DIR}/cpp/app/system_check.cpp)
  target_include_directories(quadctl_system PUBLIC ${CMAKE_SOURCE_DIR}/cpp)
  # the 1 kHz loop against RobotBackend (thread_allocations() comes from the executable)
  add_library(quadctl_loop STATIC ${CMAKE_SOURCE_DIR}/cpp/app/loop_parts.cpp
              ${CMAKE_SOURCE_DIR}/cpp/app/control_loop.cpp ${CMAKE_SOURCE_DIR}/cpp/app/high_level_loop.cpp)
  target_link_libraries(quadctl_loop PUBLIC quadctl_control quadctl_comm)
  # a controller run (start-up, summary) and the subcommands (app/commands/), without main: the tests
  # of the command line link it too
  # of the command line link it too. The robot build: sim and emulate-go1 are
  # commands/without_simulation.cpp instead.
  set(QUADCTL_COMMAND_SOURCES ${CMAKE_SOURCE_DIR}/cpp/app/commands/go1_low.cpp
      ${CMAKE_SOURCE_DIR}/cpp/app/commands/go1_high.cpp ${CMAKE_SOURCE_DIR}/cpp/app/commands/config.cpp
      ${CMAKE_SOURCE_DIR}/cpp/app/commands/doctor.cpp)
  if(QUADCTL_SIMULATION)
    list(APPEND QUADCTL_COMMAND_SOURCES ${CMAKE_SOURCE_DIR}/cpp/app/commands/sim.cpp
         ${CMAKE_SOURCE_DIR}/cpp/app/commands/emulate_go1.cpp ${CMAKE_SOURCE_DIR}/cpp/app/emulator_summary.cpp)
  else()
    list(APPEND QUADCTL_COMMAND_SOURCES ${CMAKE_SOURCE_DIR}/cpp/app/commands/without_simulation.cpp)
  endif()
  add_library(quadctl_run STATIC ${CMAKE_SOURCE_DIR}/cpp/app/cli.cpp ${CMAKE_SOURCE_DIR}/cpp/app/run_options.cpp
              ${CMAKE_SOURCE_DIR}/cpp/app/run_controller.cpp ${CMAKE_SOURCE_DIR}/cpp/app/run_summary.cpp
              ${CMAKE_SOURCE_DIR}/cpp/app/check_offsets.cpp ${QUADCTL_COMMAND_SOURCES})
  target_link_libraries(quadctl_run PUBLIC quadctl_loop quadctl_system quadctl_app quadctl_backends quadctl_comm
                                           quadctl_source_dir CLI11::CLI11 nlohmann_json::nlohmann_json)
  if(QUADCTL_SIMULATION)
    target_link_libraries(quadctl_run PUBLIC quadctl_mujoco quadctl_emulator)
  endif()
  add_executable(quadctl ${CMAKE_SOURCE_DIR}/cpp/app/main.cpp)
  target_link_libraries(quadctl PRIVATE quadctl_allocation_counter quadctl_run)
  # a log's robot states through the controller step alone, compared bit for bit (tools/cross-arm64.sh)
  add_executable(replay_controller ${CMAKE_SOURCE_DIR}/tools/replay_controller.cpp)
  target_link_libraries(replay_controller PRIVATE quadctl_allocation_counter quadctl_run)
endif()

# --- Python module quadctl._core, written next to the package sources -------------------------
if(QUADCTL_PYTHON_MODULE)
  file(GLOB QUADCTL_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cpp/bindings/*.cpp)
  pybind11_add_module(_core ${QUADCTL_BINDING_SOURCES})
  target_link_libraries(_core PRIVATE quadctl_app quadctl_go1)
  if(NOT SKBUILD_STATE STREQUAL "wheel")  # a wheel gets its own copy (below)
    set_target_properties(_core PROPERTIES
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_SOURCE_DIR}/python/quadctl)
  endif()
endif()

# --- pip install (pyproject.toml, scikit-build-core) ------------------------------------------
if(SKBUILD_STATE STREQUAL "editable")
  # pip install -e .: a .pth naming python/, so the package, the module above and the generated
  # LCM types are imported from the working tree, in sys.path order.
  file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/quadctl-editable.pth CONTENT "${CMAKE_SOURCE_DIR}/python\n")
  install(FILES ${CMAKE_BINARY_DIR}/quadctl-editable.pth DESTINATION ${SKBUILD_PLATLIB_DIR} COMPONENT python)
elseif(SKBUILD_STATE STREQUAL "wheel")
  install(TARGETS _core LIBRARY DESTINATION quadctl COMPONENT python)
  install(DIRECTORY ${QUADCTL_LCM_PY_DIR}/ DESTINATION quadctl/msgs COMPONENT python)
endif()

# --- cmake --install, and a .deb (docs/real-robot.md, "On the robot's computer") -------------------
# The executable in PREFIX/bin, the model files and the default run configuration in
# PREFIX/share/quadctl/models (found from the executable: app/data_dir.hpp), component `quadctl`
# (pip's builds install only the component `python`, pyproject.toml). `cpack -G DEB` in the build
# directory packs the same files: the robot build's package is quadctl-robot.
if(TARGET quadctl)
  install(TARGETS quadctl RUNTIME DESTINATION bin COMPONENT quadctl)
  install(DIRECTORY ${CMAKE_SOURCE_DIR}/models/ DESTINATION share/quadctl/models COMPONENT quadctl)
  install(FILES ${CMAKE_SOURCE_DIR}/LICENSE ${CMAKE_SOURCE_DIR}/README.md DESTINATION share/doc/quadctl
          COMPONENT quadctl)
  if(QUADCTL_SIMULATION)
    set(CPACK_PACKAGE_NAME quadctl)
  else()
    set(CPACK_PACKAGE_NAME quadctl-robot)
  endif()
  set(CPACK_GENERATOR DEB)
  set(CPACK_COMPONENTS_ALL quadctl)
  set(CPACK_DEB_COMPONENT_INSTALL OFF)
  set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
  set(CPACK_PACKAGE_CONTACT "quadctl developers")
  set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Quadruped locomotion controller for the Unitree Go1 (Pedro et al., Sensors 2024)")
  set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # the run-time libraries' packages, from dpkg-shlibdeps
  include(CPack)
endif()

# --- benchmarks (print figures; not tests) ----------------------------------------------------
if(QUADCTL_BENCHMARKS)
  add_executable(bench_core ${CMAKE_SOURCE_DIR}/tools/bench/bench_core.cpp)
  target_link_libraries(bench_core PRIVATE quadctl_app)
  target_link_libraries(bench_core PRIVATE quadctl_source_dir)
  add_executable(bench_go1_wire ${CMAKE_SOURCE_DIR}/tools/bench/bench_go1_wire.cpp)
  target_link_libraries(bench_go1_wire PRIVATE quadctl_go1)
  if(QUADCTL_SIMULATION)
    add_executable(bench_mujoco ${CMAKE_SOURCE_DIR}/tools/bench/bench_mujoco.cpp)
    target_link_libraries(bench_mujoco PRIVATE quadctl_mujoco quadctl_app)
    target_link_libraries(bench_mujoco PRIVATE quadctl_source_dir)
    add_executable(bench_estimator ${CMAKE_SOURCE_DIR}/tools/bench/bench_estimator.cpp)
    target_link_libraries(bench_estimator PRIVATE quadctl_mujoco quadctl_app)
    target_link_libraries(bench_estimator PRIVATE quadctl_source_dir)
  endif()
endif()

# --- C++ tests (ctest) ------------------------------------------------------------------------
enable_testing()
file(GLOB QUADCTL_CPP_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/cpp/test_*.cpp)
# The tests that run MuJoCo (the simulator, the emulator, the model checked against MuJoCo's
# dynamics): not in the robot build.
set(QUADCTL_SIMULATION_TESTS test_estimation test_estimator_accuracy test_go1_emulator
    test_go1_sport_mode_stand_in test_leg_model_mujoco test_model_consistency test_mujoco_backend
    test_mujoco_backend_go1 test_sim_world)
foreach(src ${QUADCTL_CPP_TESTS})
  get_filename_component(name ${src} NAME_WE)
  if(NOT QUADCTL_SIMULATION AND name IN_LIST QUADCTL_SIMULATION_TESTS)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE quadctl_allocation_counter quadctl_app GTest::gtest GTest::gtest_main)
  foreach(lib quadctl_loop quadctl_system quadctl_control quadctl_backends quadctl_mujoco quadctl_go1 quadctl_comm
          quadctl_emulator)
    if(TARGET ${lib})
      target_link_libraries(${name} PRIVATE ${lib})
    endif()
  endforeach()
  target_link_libraries(${name} PRIVATE quadctl_source_dir)
  add_test(NAME ${name} COMMAND ${name})
endforeach()
