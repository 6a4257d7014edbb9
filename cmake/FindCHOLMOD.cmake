# FindCHOLMOD
# -----------
# Debian's SuiteSparse 5.12 ships neither a CMake package for CHOLMOD nor a pkg-config file.
# This module finds cholmod.h and libcholmod (plus the SuiteSparse libraries it needs) and defines
# the imported target CHOLMOD::CHOLMOD.
#
#   CHOLMOD_FOUND, CHOLMOD_INCLUDE_DIR, CHOLMOD_LIBRARY, CHOLMOD_VERSION

find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
find_library(CHOLMOD_LIBRARY cholmod)
find_library(CHOLMOD_SUITESPARSECONFIG_LIBRARY suitesparseconfig)
find_library(CHOLMOD_AMD_LIBRARY amd)
find_library(CHOLMOD_COLAMD_LIBRARY colamd)

if(CHOLMOD_INCLUDE_DIR AND EXISTS "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h")
  file(STRINGS "${CHOLMOD_INCLUDE_DIR}/cholmod_core.h" _cholmod_version_lines
       REGEX "#define CHOLMOD_(MAIN|SUB|SUBSUB)_VERSION[ \t]+[0-9]+")
  foreach(_part MAIN SUB SUBSUB)
    string(REGEX REPLACE ".*#define CHOLMOD_${_part}_VERSION[ \t]+([0-9]+).*" "\\1" _v "${_cholmod_version_lines}")
    list(APPEND _cholmod_version ${_v})
  endforeach()
  list(JOIN _cholmod_version "." CHOLMOD_VERSION)
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(CHOLMOD
  REQUIRED_VARS CHOLMOD_LIBRARY CHOLMOD_INCLUDE_DIR CHOLMOD_SUITESPARSECONFIG_LIBRARY
  VERSION_VAR CHOLMOD_VERSION)

if(CHOLMOD_FOUND AND NOT TARGET CHOLMOD::CHOLMOD)
  add_library(CHOLMOD::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(CHOLMOD::CHOLMOD PROPERTIES
    IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")
  set(_cholmod_deps "${CHOLMOD_SUITESPARSECONFIG_LIBRARY}")
  foreach(_lib CHOLMOD_AMD_LIBRARY CHOLMOD_COLAMD_LIBRARY)
    if(${_lib})
      list(APPEND _cholmod_deps "${${_lib}}")
    endif()
  endforeach()
  set_property(TARGET CHOLMOD::CHOLMOD PROPERTY INTERFACE_LINK_LIBRARIES "${_cholmod_deps}")
endif()
# CHOLMOD::headers: the headers alone, and DATI_CHOLMOD_LIBRARY, the library's soname, which
# solver/cholmod_solver.cpp loads (dlopen) on first use instead of linking it.
if(CHOLMOD_FOUND AND NOT TARGET CHOLMOD::headers)
  get_filename_component(_cholmod_real "${CHOLMOD_LIBRARY}" REALPATH)
  get_filename_component(_cholmod_name "${_cholmod_real}" NAME)
  string(REGEX MATCH "^libcholmod\\.so\\.[0-9]+" CHOLMOD_SONAME "${_cholmod_name}")
  if(NOT CHOLMOD_SONAME)
    set(CHOLMOD_SONAME "${_cholmod_name}")
  endif()
  add_library(CHOLMOD::headers INTERFACE IMPORTED)
  set_target_properties(CHOLMOD::headers PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "DATI_CHOLMOD_LIBRARY=\"${CHOLMOD_SONAME}\"")
endif()
mark_as_advanced(CHOLMOD_INCLUDE_DIR CHOLMOD_LIBRARY CHOLMOD_SUITESPARSECONFIG_LIBRARY
                 CHOLMOD_AMD_LIBRARY CHOLMOD_COLAMD_LIBRARY)
