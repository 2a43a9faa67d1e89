cmake_minimum_required(VERSION 3.16)
project(flexarm VERSION 0.2.0 LANGUAGES CXX)

option(FLEXARM_BUILD_TESTS "Build the gtest suite" ON)
option(FLEXARM_BUILD_CLI "Build the flexarm-cpp command-line tool (needs nlohmann_json and toml++)" ON)
option(FLEXARM_BUILD_BENCH "Build the benchmark timer" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The n-joint arm (plant.kind = "flexible_joint") needs Pinocchio, a compiled library; the rest of
# flexarm builds without it. AUTO: on when found, with the prefix of the PyPI wheels (`pin`,
# `libpinocchio`, `cmeel-eigen`, `cmeel-urdfdom-headers`) asked of $PYTHON or python3.
set(FLEXARM_WITH_PINOCCHIO AUTO CACHE STRING "Build the n-joint arm on Pinocchio: ON, OFF or AUTO (on when found)")
if(NOT FLEXARM_WITH_PINOCCHIO STREQUAL "OFF")
  include(${CMAKE_CURRENT_SOURCE_DIR}/pinocchio/find_pinocchio.cmake)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

add_library(flexarm INTERFACE)
add_library(flexarm::flexarm ALIAS flexarm)
target_compile_features(flexarm INTERFACE cxx_std_17)
target_link_libraries(flexarm INTERFACE Eigen3::Eigen)
target_include_directories(flexarm INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

install(TARGETS flexarm EXPORT flexarmTargets)
install(DIRECTORY include/flexarm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT flexarmTargets NAMESPACE flexarm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexarm)
configure_package_config_file(cmake/flexarmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/flexarmConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexarm)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/flexarmConfigVersion.cmake COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/flexarmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/flexarmConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/flexarm)

# The core's heavy parts (simulate with every loop, Eigen's decompositions: core/linalg.hpp) compiled
# once for the programs built here: with FLEXARM_COMPILED_CORE a translation unit that includes the
# core compiles only its own code (about 8 s of g++ instead of 40). The installed core stays
# header-only; flexarm_compiled is not installed.
add_library(flexarm_compiled STATIC src/compiled_core.cpp)
target_link_libraries(flexarm_compiled PUBLIC flexarm::flexarm)
target_compile_definitions(flexarm_compiled PUBLIC FLEXARM_COMPILED_CORE=1)

set(FLEXARM_SPEC_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../spec)

if(FLEXARM_BUILD_CLI OR FLEXARM_BUILD_TESTS)
  find_package(nlohmann_json 3.10 REQUIRED)
endif()

if(FLEXARM_BUILD_CLI OR FLEXARM_BUILD_TESTS)
  find_package(tomlplusplus 3 REQUIRED)
endif()

if(FLEXARM_BUILD_CLI)
  # Built-in scenarios: spec/scenarios of this source tree, and <prefix>/share/flexarm/scenarios
  # once installed (found relative to the installed executable).
  file(RELATIVE_PATH FLEXARM_INSTALLED_SCENARIOS "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}"
    "${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/flexarm/scenarios")
  get_filename_component(FLEXARM_SOURCE_SCENARIOS "${FLEXARM_SPEC_DIR}/scenarios" ABSOLUTE)
  # The commit the tool is built from (provenance.commit of a run folder), checked at every build.
  set(FLEXARM_COMMIT_SOURCE "${CMAKE_CURRENT_BINARY_DIR}/source_commit.cpp")
  add_custom_target(flexarm_source_commit
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${FLEXARM_COMMIT_SOURCE}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/write_commit.cmake
    BYPRODUCTS ${FLEXARM_COMMIT_SOURCE} VERBATIM)
  add_executable(flexarm-cpp cli/main.cpp ${FLEXARM_COMMIT_SOURCE})
  add_dependencies(flexarm-cpp flexarm_source_commit)
  target_link_libraries(flexarm-cpp PRIVATE flexarm_compiled nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
  target_compile_definitions(flexarm-cpp PRIVATE FLEXARM_VERSION="${PROJECT_VERSION}" FLEXARM_SCENARIO_DIR="${FLEXARM_SOURCE_SCENARIOS}"
    FLEXARM_INSTALLED_SCENARIOS="${FLEXARM_INSTALLED_SCENARIOS}")
  target_compile_options(flexarm-cpp PRIVATE -Wall -Wextra)
  install(TARGETS flexarm-cpp)
  install(DIRECTORY ${FLEXARM_SPEC_DIR}/scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/flexarm/scenarios
    FILES_MATCHING PATTERN "*.toml" PATTERN "json" EXCLUDE)
endif()

if(FLEXARM_BUILD_BENCH)
  add_executable(flexarm-bench bench/bench_core.cpp)
  target_link_libraries(flexarm-bench PRIVATE flexarm_compiled)
endif()

if(FLEXARM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  # The test programs' own code (the cases, the harnesses) compiles at -O1, not the build type's -O3:
  # what they test runs at -O3 (flexarm_compiled, flexarm_pinocchio, flexarm-cpp). g++ takes a fifth
  # to a half less time on flexarm-tests' units at -O1 (measured on a machine whose speed varied), a
  # quarter less on the arm tests' (mostly template instantiation) and on fuzz_reader's. x86-64's floating point is IEEE at every level (no FMA
  # without -march, no -ffast-math), so the goldens the tests check stay bit for bit. Empty: the
  # build type's level.
  set(FLEXARM_TESTS_OPTIMIZATION "-O1" CACHE STRING "Optimisation flag of the test programs' own code (empty: the build type's)")
  set(FLEXARM_TEST_OPT $<$<CXX_COMPILER_ID:GNU,Clang>:${FLEXARM_TESTS_OPTIMIZATION}>)
  # One precompiled header of gtest, the core and the CLI readers for the test files.
  set(FLEXARM_TEST_PCH <gtest/gtest.h> <nlohmann/json.hpp> <flexarm/flexarm.hpp>)
  add_executable(flexarm-tests
    tests/test_golden.cpp tests/test_rk4_order.cpp tests/test_energy.cpp tests/test_lyapunov.cpp
    tests/test_no_alloc.cpp tests/test_validation.cpp tests/test_cli.cpp tests/test_options.cpp
    tests/test_beam_modes.cpp tests/test_flexible_link.cpp tests/test_link_filters.cpp tests/test_link_elastic_drive.cpp tests/test_link_strain.cpp tests/test_record_every.cpp tests/test_stiffness_estimate.cpp
    tests/test_backstepping.cpp tests/test_adaptive.cpp
    tests/test_cli_input.cpp tests/test_cli_publish.cpp)
  target_include_directories(flexarm-tests PRIVATE cli)
  target_link_libraries(flexarm-tests PRIVATE flexarm_compiled nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus GTest::gtest_main)
  target_precompile_headers(flexarm-tests PRIVATE ${FLEXARM_TEST_PCH} ${CMAKE_CURRENT_SOURCE_DIR}/cli/scenario_input.hpp)
  target_compile_definitions(flexarm-tests PRIVATE FLEXARM_SPEC_DIR="${FLEXARM_SPEC_DIR}"
    FLEXARM_CLI="$<TARGET_FILE:flexarm-cpp>" FLEXARM_FUZZ_READER="$<TARGET_FILE:fuzz_reader>"
    FLEXARM_BINARY_DIR="${CMAKE_CURRENT_BINARY_DIR}" FLEXARM_CMAKE="${CMAKE_COMMAND}")
  target_compile_options(flexarm-tests PRIVATE -Wall -Wextra ${FLEXARM_TEST_OPT})
  # The test files compile as two unity translation units, not one each: the core's, Eigen's and
  # gtest's templates are then instantiated and optimised once per unit (nine of the files took
  # 64 s of CPU as one unit, about 370 s as nine). A helper a test file defines in its anonymous
  # namespace must not clash with another file's (shared helpers: tests/common.hpp).
  set_target_properties(flexarm-tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 10)
  # The reader's fuzz harness: fuzz_reader DIR prints "<file>\t<outcome>" for each scenario file.
  add_executable(fuzz_reader tests/fuzz_reader.cpp)
  target_include_directories(fuzz_reader PRIVATE cli)
  target_link_libraries(fuzz_reader PRIVATE flexarm_compiled nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
  target_compile_options(fuzz_reader PRIVATE -Wall -Wextra ${FLEXARM_TEST_OPT})
  add_dependencies(flexarm-tests fuzz_reader)
  if(FLEXARM_BUILD_CLI)
    add_dependencies(flexarm-tests flexarm-cpp)
  endif()
  include(GoogleTest)
  gtest_discover_tests(flexarm-tests)
endif()

if(FLEXARM_PINOCCHIO_FOUND)
  add_subdirectory(pinocchio)
  # make bench's baseline for the fixed-step arm rows (a plain-PD loop on Pinocchio, bench/bench.py):
  # one Pinocchio translation unit, so outside the default build (make bench builds it).
  if(FLEXARM_BUILD_BENCH)
    find_package(nlohmann_json 3 REQUIRED)
    add_executable(flexarm-arm-pd-loop EXCLUDE_FROM_ALL bench/arm_pd_loop.cpp)
    target_link_libraries(flexarm-arm-pd-loop PRIVATE pinocchio::pinocchio_default pinocchio::pinocchio_parsers nlohmann_json::nlohmann_json)
    target_compile_features(flexarm-arm-pd-loop PRIVATE cxx_std_17)
  endif()
  if(FLEXARM_BUILD_TESTS)
    add_executable(flexarm-arm-tests tests/test_arm_regressor.cpp tests/test_arm_loop.cpp tests/test_arm_no_alloc.cpp)
    target_link_libraries(flexarm-arm-tests PRIVATE flexarm_pinocchio nlohmann_json::nlohmann_json GTest::gtest_main)
    target_compile_definitions(flexarm-arm-tests PRIVATE FLEXARM_SPEC_DIR="${FLEXARM_SPEC_DIR}")
    if(FLEXARM_ROBOTS_DIR)
      target_compile_definitions(flexarm-arm-tests PRIVATE FLEXARM_ROBOTS_DIR="${FLEXARM_ROBOTS_DIR}")
    endif()
    target_compile_options(flexarm-arm-tests PRIVATE -Wall -Wextra ${FLEXARM_TEST_OPT})
    # One unit, as above, without a precompiled header: for a single unit it only adds its own compile.
    set_target_properties(flexarm-arm-tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 10)
    gtest_discover_tests(flexarm-arm-tests)
  endif()
endif()
