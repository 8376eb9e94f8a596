# Builds rveplugin.so, the LAMMPS plugin with all rve fix styles, against the
# headers of the installed lammps wheel. The wheel's own CMake package is not used
# (its prefix is computed one level too high and it cannot find MPI), and the plugin
# is deliberately not linked against liblammps.so: LAMMPS symbols resolve from the
# library that loads the plugin.
cmake_minimum_required(VERSION 3.18)
project(rvelab_plugin LANGUAGES CXX)

find_package(Python COMPONENTS Interpreter REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/lammps_paths.py"
  OUTPUT_VARIABLE _paths RESULT_VARIABLE _rc ERROR_VARIABLE _err)
if(NOT _rc EQUAL 0)
  message(FATAL_ERROR "locating the lammps wheel failed: ${_err}")
endif()
string(REPLACE "\n" ";" _paths "${_paths}")
foreach(_line IN LISTS _paths)
  if(_line MATCHES "^([A-Z_]+)=(.*)$")
    set(${CMAKE_MATCH_1} "${CMAKE_MATCH_2}")
  endif()
endforeach()

# a test builds a copy that claims another LAMMPS version, to check the refusal
set(RVELAB_CLAIM_LAMMPS_VERSION_NUM "${LAMMPS_VERSION_NUM}" CACHE STRING
    "LAMMPS version number the plugin is built for")
if(NOT DEFINED SKBUILD_PROJECT_VERSION)
  set(SKBUILD_PROJECT_VERSION "dev")
endif()
message(STATUS "rvelab plugin for LAMMPS ${LAMMPS_VERSION} (${RVELAB_CLAIM_LAMMPS_VERSION_NUM}), "
               "headers ${LAMMPS_INCLUDE_DIR}, mpi.h ${MPI_INCLUDE_DIR}")

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

file(GLOB FIX_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/../lammps_fixes/*.cpp")
add_library(rveplugin MODULE rveplugin.cpp ${FIX_SOURCES})
set_target_properties(rveplugin PROPERTIES PREFIX "" SUFFIX ".so" CXX_STANDARD 17
                                           CXX_STANDARD_REQUIRED ON)
target_include_directories(rveplugin PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}"
  "${CMAKE_CURRENT_SOURCE_DIR}/../lammps_fixes" "${LAMMPS_INCLUDE_DIR}" "${MPI_INCLUDE_DIR}")
target_compile_definitions(rveplugin PRIVATE LAMMPS_SMALLBIG
  RVELAB_LAMMPS_VERSION_NUM=${RVELAB_CLAIM_LAMMPS_VERSION_NUM}
  RVELAB_LAMMPS_VERSION="${LAMMPS_VERSION}"
  RVELAB_VERSION="${SKBUILD_PROJECT_VERSION}")
target_compile_options(rveplugin PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_link_libraries(rveplugin PRIVATE ${CMAKE_DL_LIBS})

# build facts for `rvelab info`
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/build_info.json"
  "{\"lammps_version_num\": ${RVELAB_CLAIM_LAMMPS_VERSION_NUM}, \"lammps_version\": \"${LAMMPS_VERSION}\", "
  "\"lammps_wheel\": \"${LAMMPS_WHEEL_VERSION}\", \"fix_styles\": [\"rve/linear\", \"rve/periodic\", \"rve/traction\", \"rve/relax\", \"rve/ellipse/wall\", \"rve/ellipse/history\"], \"pair_styles\": [\"rve/ellipse\"], \"compute_styles\": [\"rve/ellipse/contacts\"]}\n")

install(TARGETS rveplugin LIBRARY DESTINATION rvelab/plugins)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/build_info.json" DESTINATION rvelab/plugins)
