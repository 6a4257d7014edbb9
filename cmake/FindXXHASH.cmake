# FindXXHASH
# ----------
# Finds the xxHash library (Debian's libxxhash-dev: xxhash.h and libxxhash) and defines the
# imported target XXHASH::XXHASH. Debian ships neither a CMake package nor a pkg-config file that
# every release agrees on, so this looks for the header and the library directly.
#
#   XXHASH_FOUND, XXHASH_INCLUDE_DIR, XXHASH_LIBRARY, XXHASH_VERSION

find_path(XXHASH_INCLUDE_DIR xxhash.h)
find_library(XXHASH_LIBRARY xxhash)

if(XXHASH_INCLUDE_DIR AND EXISTS "${XXHASH_INCLUDE_DIR}/xxhash.h")
  file(STRINGS "${XXHASH_INCLUDE_DIR}/xxhash.h" _xxhash_version_lines
       REGEX "#define XXH_VERSION_(MAJOR|MINOR|RELEASE)[ \t]+[0-9]+")
  foreach(_part MAJOR MINOR RELEASE)
    string(REGEX REPLACE ".*#define XXH_VERSION_${_part}[ \t]+([0-9]+).*" "\\1" _v "${_xxhash_version_lines}")
    list(APPEND _xxhash_version ${_v})
  endforeach()
  list(JOIN _xxhash_version "." XXHASH_VERSION)
endif()

include(FindPackageHandleStandardArgs)
find_package_handle_standard_args(XXHASH
  REQUIRED_VARS XXHASH_LIBRARY XXHASH_INCLUDE_DIR
  VERSION_VAR XXHASH_VERSION)

if(XXHASH_FOUND AND NOT TARGET XXHASH::XXHASH)
  add_library(XXHASH::XXHASH UNKNOWN IMPORTED)
  set_target_properties(XXHASH::XXHASH PROPERTIES
    IMPORTED_LOCATION "${XXHASH_LIBRARY}"
    INTERFACE_INCLUDE_DIRECTORIES "${XXHASH_INCLUDE_DIR}")
endif()
mark_as_advanced(XXHASH_INCLUDE_DIR XXHASH_LIBRARY)
