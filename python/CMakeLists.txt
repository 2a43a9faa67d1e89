cmake_minimum_required(VERSION 3.18)
project(flexarm_python LANGUAGES CXX)
# Set here, not left to Pinocchio's config (which sets it when the arm is built): the core's compile
# lines are then the same with and without the arm, so adding it (make arm) does not compile the
# core again.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
find_package(nanobind CONFIG REQUIRED)
# The n-joint arm (plant.kind = "flexible_joint") when Pinocchio is found (cpp/pinocchio): looked
# for first so that Eigen comes from the same prefix as Pinocchio's.
set(FLEXARM_WITH_PINOCCHIO AUTO CACHE STRING "Build the n-joint arm on Pinocchio: ON, OFF or AUTO (on when found)")
set(FLEXARM_PINOCCHIO_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../cpp/pinocchio)
if(NOT FLEXARM_WITH_PINOCCHIO STREQUAL "OFF" AND EXISTS ${FLEXARM_PINOCCHIO_DIR}/CMakeLists.txt)
  set(FLEXARM_PYTHON ${Python_EXECUTABLE})
  include(${FLEXARM_PINOCCHIO_DIR}/find_pinocchio.cmake)
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# The header-only core and the contract live beside this folder in the repository; an sdist carries
# a copy of both in _vendor/ (scripts/dist.sh puts it there).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/../cpp/include/flexarm/flexarm.hpp)
  set(FLEXARM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
elseif(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/_vendor/cpp/include/flexarm/flexarm.hpp)
  set(FLEXARM_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/_vendor)
else()
  message(FATAL_ERROR "flexarm: the C++ core headers are missing (neither ../cpp nor _vendor/cpp); build from the repository or from an sdist made by scripts/dist.sh")
endif()

# NOMINSIZE: nanobind builds for size (-Os) by default; the step loop wants -O3.
# Several translation units, so that a build on several cores compiles them side by side:
# FLEXARM_COMPILED_CORE makes the core's heavy parts (simulate's loops, Eigen's decompositions)
# declared only, compiled once in core_simulate.cpp (the one joint), core_link_loop.cpp (the
# flexible link) and core_linalg.cpp (Eigen's decompositions, about a quarter of the core's compile
# time); core_batch.cpp is simulate_batch, _core.cpp the rest of the bindings. On two cores more
# files cost more than they save: each parses the core, nanobind and Eigen again.
nanobind_add_module(_core NB_STATIC NOMINSIZE src/core_linalg.cpp src/core_simulate.cpp src/_core.cpp src/core_batch.cpp src/core_link_loop.cpp)
# Eigen's decompositions run a few times per run (setting a model up, the step check), never in a
# step loop: built for size they compile in about a fifth less time (-Os comes after -O3, the last
# one counts), with the same results (Eigen's arithmetic does not depend on the level).
set_source_files_properties(src/core_linalg.cpp PROPERTIES COMPILE_OPTIONS -Os)
target_include_directories(_core PRIVATE ${FLEXARM_ROOT}/cpp/include)
target_compile_definitions(_core PRIVATE FLEXARM_COMPILED_CORE=1)
target_compile_features(_core PRIVATE cxx_std_17)
target_link_libraries(_core PRIVATE Eigen3::Eigen)
install(TARGETS _core LIBRARY DESTINATION flexarm)

# The lesson's scenarios, and in core/ those that need core-profile options (arms, flexible links).
file(GLOB FLEXARM_SCENARIOS ${FLEXARM_ROOT}/spec/scenarios/*.toml ${FLEXARM_ROOT}/spec/scenarios/core/*.toml)
install(FILES ${FLEXARM_ROOT}/spec/schema/scenario.schema.json DESTINATION flexarm/data)
install(FILES ${FLEXARM_SCENARIOS} DESTINATION flexarm/data/scenarios)

# The commit the package is built from (provenance.commit of a run folder, flexarm.cli.source_commit):
# git's HEAD when git tracks this file, else an empty file (an sdist, no git). Found at configure time,
# which every pip install runs.
set(FLEXARM_BUILD_COMMIT "")
execute_process(COMMAND git -C ${CMAKE_CURRENT_SOURCE_DIR} ls-files --error-unmatch CMakeLists.txt
  RESULT_VARIABLE FLEXARM_GIT_TRACKED OUTPUT_QUIET ERROR_QUIET)
if(FLEXARM_GIT_TRACKED EQUAL 0)
  execute_process(COMMAND git -C ${CMAKE_CURRENT_SOURCE_DIR} rev-parse HEAD RESULT_VARIABLE FLEXARM_GIT_RC
    OUTPUT_VARIABLE FLEXARM_GIT_HEAD OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(FLEXARM_GIT_RC EQUAL 0 AND FLEXARM_GIT_HEAD MATCHES "^[0-9a-f]+$")
    set(FLEXARM_BUILD_COMMIT ${FLEXARM_GIT_HEAD})
  endif()
endif()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/build_commit.txt "${FLEXARM_BUILD_COMMIT}")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/build_commit.txt DESTINATION flexarm/data)

# The arm is a module of its own: _core does not link it (nor see Pinocchio's flags), so a build that
# adds the arm later (make arm) compiles the arm only; importing _pinocchio hands _core the arm's
# simulate (src/arm_handle.hpp).
if(FLEXARM_PINOCCHIO_FOUND)
  add_subdirectory(${FLEXARM_PINOCCHIO_DIR} ${CMAKE_CURRENT_BINARY_DIR}/flexarm_pinocchio)
  nanobind_add_module(_pinocchio NB_STATIC NOMINSIZE src/_pinocchio.cpp)
  target_link_libraries(_pinocchio PRIVATE flexarm_pinocchio)
  # _pinocchio.cpp includes the whole core but calls none of its loops nor Eigen's decompositions:
  # with FLEXARM_COMPILED_CORE it sees those declared only (59 -> 9 s of CPU), as the arm's library
  # files do (cpp/pinocchio/CMakeLists.txt). Nothing it uses is left undefined (test_arm imports it).
  target_compile_definitions(_pinocchio PRIVATE FLEXARM_COMPILED_CORE=1)
  # Pinocchio's shared libraries stay in the prefix of its wheels.
  set_target_properties(_pinocchio PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
  install(TARGETS _pinocchio LIBRARY DESTINATION flexarm)
  install(DIRECTORY ${FLEXARM_ROOT}/spec/urdf/ DESTINATION flexarm/data/urdf)
endif()
