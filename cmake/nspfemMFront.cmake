# nspfemMFront.cmake — compile MFront behaviours (.mfront files) into a
# shared library that nspfem loads at run time (generic interface).
#
# Usage, in a host project's CMakeLists.txt:
#
#   list(APPEND CMAKE_MODULE_PATH /path/to/nspfem/cmake)
#   include(nspfemMFront)
#   nspfem_add_mfront_library(soil_behaviours
#     SOURCES mfront/MisesVocePlasticity.mfront
#             mfront/TrescaPerfectPlasticity.mfront
#             mfront/IsotropicElasticity.mfront)
#   # the library's path, for the host to give nspfem:
#   get_target_property(lib soil_behaviours NSPFEM_MFRONT_LIBRARY)
#
# Options:
#   SOURCES <files...>       .mfront files (relative to the current source
#                            directory or absolute); all go into one library.
#   LIBRARY_NAME <name>      the library MFront writes, lib<name>.so; MFront's
#                            default is `Behaviour`. Sources that set
#                            `@Library Soil;` make the generic interface write
#                            libSoil-generic.so: give `Soil-generic` then.
#   OUTPUT_DIRECTORY <dir>   where mfront runs (default:
#                            ${CMAKE_CURRENT_BINARY_DIR}/<target>-mfront; a
#                            relative path is relative to
#                            ${CMAKE_CURRENT_BINARY_DIR}); the library is
#                            <dir>/src/lib<name>.so.
#
# The plain command line it runs is:
#
#   mfront --obuild --interface=generic A.mfront B.mfront
#
# which generates the C++ sources in ./include and ./src and builds
# ./src/libBehaviour.so. The executable is found as `mfront` on PATH or
# given with -DNSPFEM_MFRONT_EXECUTABLE=/path/to/mfront; the command runs with
# that executable's folder first on PATH, since the Makefile mfront generates
# calls `tfel-config` from there.

include_guard(GLOBAL)

function(nspfem_add_mfront_library target)
  cmake_parse_arguments(ARG "" "LIBRARY_NAME;OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR
      "nspfem_add_mfront_library(${target}): unknown arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "nspfem_add_mfront_library(${target}): no SOURCES given")
  endif()
  if(NOT ARG_LIBRARY_NAME)
    set(ARG_LIBRARY_NAME Behaviour)
  endif()
  if(NOT ARG_OUTPUT_DIRECTORY)
    set(ARG_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/${target}-mfront")
  endif()
  get_filename_component(ARG_OUTPUT_DIRECTORY "${ARG_OUTPUT_DIRECTORY}" ABSOLUTE
    BASE_DIR "${CMAKE_CURRENT_BINARY_DIR}")

  find_program(NSPFEM_MFRONT_EXECUTABLE mfront
    DOC "MFront code generator (TFEL), used by nspfem_add_mfront_library")
  if(NOT NSPFEM_MFRONT_EXECUTABLE)
    message(FATAL_ERROR
      "nspfem_add_mfront_library(${target}): `mfront` was not found on PATH; "
      "install TFEL/MFront or pass -DNSPFEM_MFRONT_EXECUTABLE=/path/to/mfront")
  endif()

  set(sources)
  foreach(s IN LISTS ARG_SOURCES)
    get_filename_component(abs "${s}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    if(NOT EXISTS "${abs}")
      message(FATAL_ERROR "nspfem_add_mfront_library(${target}): no file ${abs}")
    endif()
    list(APPEND sources "${abs}")
  endforeach()

  set(library
    "${ARG_OUTPUT_DIRECTORY}/src/${CMAKE_SHARED_LIBRARY_PREFIX}${ARG_LIBRARY_NAME}${CMAKE_SHARED_LIBRARY_SUFFIX}")
  file(MAKE_DIRECTORY "${ARG_OUTPUT_DIRECTORY}")
  get_filename_component(mfront_bin "${NSPFEM_MFRONT_EXECUTABLE}" DIRECTORY)
  add_custom_command(
    OUTPUT "${library}"
    COMMAND ${CMAKE_COMMAND} -E env "PATH=${mfront_bin}:$ENV{PATH}"
            "${NSPFEM_MFRONT_EXECUTABLE}" --obuild --interface=generic ${sources}
    WORKING_DIRECTORY "${ARG_OUTPUT_DIRECTORY}"
    DEPENDS ${sources}
    COMMENT "mfront --obuild --interface=generic: ${target} (${ARG_LIBRARY_NAME})"
    VERBATIM)
  add_custom_target(${target} ALL DEPENDS "${library}")
  set_target_properties(${target} PROPERTIES NSPFEM_MFRONT_LIBRARY "${library}")
endfunction()
