# flexarm_pinocchio: the n-joint arm (plant kind "flexible_joint") on Pinocchio, a compiled library
# beside the header-only core. Included by cpp/CMakeLists.txt and python/CMakeLists.txt after
# find_package(pinocchio); defines FLEXARM_WITH_PINOCCHIO for everything that links it.
#
# arm_dynamics.cpp is the only translation unit including Pinocchio (1.5 to 3 minutes and 2.5 GB
# to compile with g++ 12 -O3); it is a target of its own, whose job pool keeps it to one compiler
# at a time under Ninja, while the arm's other files compile beside it.
set_property(GLOBAL APPEND PROPERTY JOB_POOLS flexarm_pinocchio=1)
add_library(flexarm_pinocchio_dynamics OBJECT ${CMAKE_CURRENT_LIST_DIR}/src/arm_dynamics.cpp)
add_library(flexarm_pinocchio STATIC
  $<TARGET_OBJECTS:flexarm_pinocchio_dynamics>
  ${CMAKE_CURRENT_LIST_DIR}/src/arm_linear.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/arm_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/src/urdf_transmissions.cpp)
set_target_properties(flexarm_pinocchio_dynamics PROPERTIES JOB_POOL_COMPILE flexarm_pinocchio)
foreach(t flexarm_pinocchio_dynamics flexarm_pinocchio)
  set_target_properties(${t} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_features(${t} PUBLIC cxx_std_17)
  target_include_directories(${t} PUBLIC ${CMAKE_CURRENT_LIST_DIR}/include ${CMAKE_CURRENT_LIST_DIR}/../include)
  target_compile_definitions(${t} PUBLIC FLEXARM_WITH_PINOCCHIO=1)
  # The arm's files include the whole core (sim/simulate.hpp) but call none of its loops nor Eigen's
  # decompositions (core/linalg.hpp): with FLEXARM_COMPILED_CORE they see those declared only, and
  # g++ no longer instantiates them in each (arm_dynamics.cpp 143 -> 65 s of CPU). Set here, for the
  # C++ build and the Python package alike, so both compile these files with the same line (ccache
  # then compiles them once per test run).
  target_compile_definitions(${t} PRIVATE FLEXARM_COMPILED_CORE=1)
endforeach()
# <transmission> elements are read with tinyxml2, which Pinocchio's URDF parser already needs (its
# wheels' prefix has it).
find_package(tinyxml2 CONFIG REQUIRED)
target_link_libraries(flexarm_pinocchio_dynamics PRIVATE Eigen3::Eigen pinocchio::pinocchio_default pinocchio::pinocchio_parsers tinyxml2::tinyxml2)
target_link_libraries(flexarm_pinocchio PUBLIC Eigen3::Eigen ${CMAKE_DL_LIBS}
  PRIVATE pinocchio::pinocchio_default pinocchio::pinocchio_parsers tinyxml2::tinyxml2)
# Where a relative arm.urdf is looked up (after $FLEXARM_URDF_PATH and data/urdf beside the binary).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/src/arm_loop.cpp PROPERTIES COMPILE_DEFINITIONS
  "FLEXARM_SHIPPED_URDF_DIR=\"${CMAKE_CURRENT_LIST_DIR}/../../spec/urdf\";$<$<BOOL:${FLEXARM_ROBOTS_DIR}>:FLEXARM_ROBOTS_DIR=\"${FLEXARM_ROBOTS_DIR}\">")
