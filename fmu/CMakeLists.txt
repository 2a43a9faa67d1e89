# flexarm's FMUs (FMI 2.0 and 3.0) built from the C++ core:
#   cmake -S fmu -B fmu/build && cmake --build fmu/build      => fmu/build/*.fmu
cmake_minimum_required(VERSION 3.16)
project(flexarm_fmu VERSION 0.2.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_VISIBILITY_PRESET hidden)
set(CMAKE_VISIBILITY_INLINES_HIDDEN ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
get_target_property(EIGEN_INCLUDE Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
list(GET EIGEN_INCLUDE 0 EIGEN_INCLUDE)

set(FMU_SRC ${CMAKE_CURRENT_SOURCE_DIR}/src)
set(CORE_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/../cpp/include)
set(FMI2_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/third_party/fmi2)
set(FMI3_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/third_party/fmi3)

# Platform folders: FMI 2 "linux64", FMI 3 "x86_64-linux" (and the other usual ones).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  set(arch x86_64)
elseif(CMAKE_SYSTEM_PROCESSOR MATCHES "^(aarch64|arm64|ARM64)$")
  set(arch aarch64)
else()
  set(arch ${CMAKE_SYSTEM_PROCESSOR})
endif()
if(WIN32)
  set(FMI2_PLATFORM win64)
  set(FMI3_PLATFORM ${arch}-windows)
elseif(APPLE)
  set(FMI2_PLATFORM darwin64)
  set(FMI3_PLATFORM ${arch}-darwin)
else()
  set(FMI2_PLATFORM linux64)
  set(FMI3_PLATFORM ${arch}-linux)
endif()

set(FLEXARM_FMI_VERSIONS 2 3)

# The FMI 2 and 3 glue and the description writer are the same sources with the same flags for every
# FMU (they see a unit through unit.hpp alone): each is compiled once and linked into every FMU.
add_library(flexarm_describe_main OBJECT ${FMU_SRC}/write_description.cpp)
target_include_directories(flexarm_describe_main PRIVATE ${FMU_SRC})
target_compile_definitions(flexarm_describe_main PRIVATE FLEXARM_FMU_VERSION="${PROJECT_VERSION}")
foreach(fmi ${FLEXARM_FMI_VERSIONS})
  add_library(flexarm_fmi${fmi}_glue OBJECT ${FMU_SRC}/fmi${fmi}.cpp)
  target_include_directories(flexarm_fmi${fmi}_glue PRIVATE ${FMU_SRC} ${FMI${fmi}_HEADERS})
endforeach()

# flexarm_fmu(NAME SHORT): the unit in src/unit_SHORT.cpp as NAME.fmu (FMI 2) and NAME-fmi3.fmu.
function(flexarm_fmu NAME SHORT)
  add_library(${NAME}_unit OBJECT ${FMU_SRC}/unit_${SHORT}.cpp)
  target_include_directories(${NAME}_unit PRIVATE ${CORE_INCLUDE} ${FMU_SRC})
  target_link_libraries(${NAME}_unit PRIVATE Eigen3::Eigen)
  target_compile_options(${NAME}_unit PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra>)

  add_executable(${NAME}_describe $<TARGET_OBJECTS:flexarm_describe_main> $<TARGET_OBJECTS:${NAME}_unit>)
  set_target_properties(${NAME}_describe PROPERTIES LINKER_LANGUAGE CXX)

  foreach(fmi ${FLEXARM_FMI_VERSIONS})
    set(lib ${NAME}_fmi${fmi})
    add_library(${lib} SHARED $<TARGET_OBJECTS:flexarm_fmi${fmi}_glue> $<TARGET_OBJECTS:${NAME}_unit>)
    set_target_properties(${lib} PROPERTIES PREFIX "" OUTPUT_NAME ${NAME} LINKER_LANGUAGE CXX
      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib/fmi${fmi}
      RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/lib/fmi${fmi})
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND NOT APPLE)
      # The C++ runtime linked in: the binary needs no particular libstdc++ on the importer's machine.
      # Only the FMI functions are exported (exports.map): an exported runtime symbol would be bound
      # to another copy of libstdc++ in the importer's process, and two runtimes' locales do not
      # mix (stream reads fail).
      target_link_options(${lib} PRIVATE -Wl,--no-undefined -static-libstdc++ -static-libgcc -Wl,--exclude-libs,ALL
        -Wl,--version-script=${CMAKE_CURRENT_SOURCE_DIR}/cmake/exports.map)
      set_property(TARGET ${lib} APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/exports.map)
    endif()
    if(fmi STREQUAL "2")
      set(fmu ${CMAKE_CURRENT_BINARY_DIR}/${NAME}.fmu)
    else()
      set(fmu ${CMAKE_CURRENT_BINARY_DIR}/${NAME}-fmi3.fmu)
    endif()
    add_custom_command(OUTPUT ${fmu}
      COMMAND ${CMAKE_COMMAND} -DMODEL=${NAME} -DFMI=${fmi} -DPLATFORM=${FMI${fmi}_PLATFORM}
        -DLIBRARY=$<TARGET_FILE:${lib}> -DDESCRIBE=$<TARGET_FILE:${NAME}_describe>
        -DSTAGE=${CMAKE_CURRENT_BINARY_DIR}/stage/${NAME}-fmi${fmi} -DOUT=${fmu}
        "-DSOURCES=fmi${fmi}.cpp\;unit_${SHORT}.cpp" -DSRC_DIR=${FMU_SRC} -DFMI_HEADERS=${FMI${fmi}_HEADERS}
        -DCORE_INCLUDE=${CORE_INCLUDE} -DLICENSE=${CMAKE_CURRENT_SOURCE_DIR}/third_party/LICENSE.txt
        -DCXX=${CMAKE_CXX_COMPILER} -DEIGEN_INCLUDE=${EIGEN_INCLUDE}
        -DEIGEN_LICENSE=${CMAKE_CURRENT_SOURCE_DIR}/third_party/eigen/COPYING.MPL2
        -DTEMPLATE=${CMAKE_CURRENT_SOURCE_DIR}/cmake/sources.CMakeLists.txt.in
        -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/pack_fmu.cmake
      DEPENDS ${lib} ${NAME}_describe ${CMAKE_CURRENT_SOURCE_DIR}/cmake/pack_fmu.cmake
        ${CMAKE_CURRENT_SOURCE_DIR}/cmake/sources.CMakeLists.txt.in
      COMMENT "Packing ${fmu}")
    add_custom_target(${NAME}_fmi${fmi}_fmu ALL DEPENDS ${fmu})
  endforeach()
endfunction()

flexarm_fmu(flexarm_closed_loop closed_loop)
flexarm_fmu(flexarm_plant plant)
flexarm_fmu(flexarm_controller controller)
flexarm_fmu(flexarm_link_closed_loop link_closed_loop)
flexarm_fmu(flexarm_link_plant link_plant)

# The core's own runs, for the tests to compare the FMUs against.
add_executable(flexarm_fmu_reference tests/reference_run.cpp)
target_include_directories(flexarm_fmu_reference PRIVATE ${CORE_INCLUDE})
target_link_libraries(flexarm_fmu_reference PRIVATE Eigen3::Eigen)
# A test program: -O1 (it compiles faster than at -O3). Its floating point is IEEE at every level (no
# FMA without -march, no -ffast-math): the tests that ask the FMUs (-O3) for its runs bit for bit pass.
target_compile_options(flexarm_fmu_reference PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-O1>)
