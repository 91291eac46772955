# DEMSPH: coupled DEM-SPH styles for LAMMPS, built as a LAMMPS plugin (demsphplugin.so).
#
#   cmake -S . -B build -D LAMMPS_SOURCE_DIR=/path/to/lammps-4Feb2025 \
#         [-D LAMMPS_DIR=/path/to/install/lib/cmake/LAMMPS]
#   cmake --build build
#
# LAMMPS_SOURCE_DIR: a LAMMPS source tree (its top directory, holding src/ and cmake/).
# LAMMPS_DIR: directory of LAMMPSConfig.cmake of the matching LAMMPS build; if given, the
#   plugin links LAMMPS::lammps and inherits its compile definitions (LAMMPS_SMALLBIG etc).
#   If not given, the plugin defines LAMMPS_SMALLBIG itself and resolves LAMMPS symbols at
#   load time from the executable that loads it.
cmake_minimum_required(VERSION 3.16)
project(demsph VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

set(LAMMPS_SOURCE_DIR "" CACHE PATH "LAMMPS source tree (top directory)")
set(DEMSPH_LAMMPS_VERSION "4 Feb 2025" CACHE STRING "LAMMPS version this plugin is written for")
option(DEMSPH_ALLOW_VERSION_MISMATCH "Build against another LAMMPS version (untested)" OFF)

if(NOT LAMMPS_SOURCE_DIR)
  message(FATAL_ERROR "Set -D LAMMPS_SOURCE_DIR=/path/to/lammps (tools/setup.sh does this for you)")
endif()
if(EXISTS "${LAMMPS_SOURCE_DIR}/src/version.h")
  set(LAMMPS_HEADER_DIR "${LAMMPS_SOURCE_DIR}/src")
elseif(EXISTS "${LAMMPS_SOURCE_DIR}/version.h")
  set(LAMMPS_HEADER_DIR "${LAMMPS_SOURCE_DIR}")
else()
  message(FATAL_ERROR "LAMMPS_SOURCE_DIR=${LAMMPS_SOURCE_DIR} holds no src/version.h")
endif()

# fail loudly on a LAMMPS version the plugin was not written for
file(STRINGS "${LAMMPS_HEADER_DIR}/version.h" _lmp_version REGEX "define LAMMPS_VERSION")
string(REGEX REPLACE ".*LAMMPS_VERSION \"([^\"]*)\".*" "\\1" _lmp_version "${_lmp_version}")
if(NOT _lmp_version STREQUAL DEMSPH_LAMMPS_VERSION)
  if(DEMSPH_ALLOW_VERSION_MISMATCH)
    message(WARNING "LAMMPS version '${_lmp_version}' is not '${DEMSPH_LAMMPS_VERSION}'")
  else()
    message(FATAL_ERROR "DEMSPH needs LAMMPS ${DEMSPH_LAMMPS_VERSION}, but ${LAMMPS_HEADER_DIR} "
      "is LAMMPS '${_lmp_version}' (override with -D DEMSPH_ALLOW_VERSION_MISMATCH=ON)")
  endif()
endif()
message(STATUS "DEMSPH: building against LAMMPS ${_lmp_version} in ${LAMMPS_HEADER_DIR}")

file(GLOB DEMSPH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/DEMSPH/*.cpp)
add_library(demsphplugin MODULE ${DEMSPH_SOURCES})
set_target_properties(demsphplugin PROPERTIES PREFIX "" SUFFIX ".so")
target_include_directories(demsphplugin PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/DEMSPH
  ${LAMMPS_HEADER_DIR} ${LAMMPS_HEADER_DIR}/GRANULAR)
target_compile_definitions(demsphplugin PRIVATE LMP_DEMSPH_PLUGIN)
# sqrt without the errno branch (results are unchanged; LAMMPS never reads errno of math calls)
target_compile_options(demsphplugin PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno>)

find_package(MPI REQUIRED COMPONENTS CXX)
target_link_libraries(demsphplugin PRIVATE MPI::MPI_CXX)

if(LAMMPS_DIR)
  find_package(LAMMPS CONFIG REQUIRED PATHS ${LAMMPS_DIR} NO_DEFAULT_PATH)
  target_link_libraries(demsphplugin PRIVATE LAMMPS::lammps)
else()
  target_compile_definitions(demsphplugin PRIVATE LAMMPS_SMALLBIG)
  if(APPLE)
    target_link_options(demsphplugin PRIVATE "-Wl,-undefined,dynamic_lookup")
  endif()
endif()

# dump h5 (doc/dump_h5.rst) needs a parallel HDF5 (Debian: libhdf5-openmpi-dev).  Without
# one the plugin builds without it (the style is then not registered).
option(DEMSPH_WITH_HDF5 "Build dump h5 (parallel HDF5 snapshots)" ON)
set(DEMSPH_HDF5_DIR "" CACHE PATH
  "Parallel HDF5: prefix or list of directories holding hdf5.h and libhdf5.so; empty: find_package(HDF5)")
set(DEMSPH_HAVE_HDF5 OFF)
if(DEMSPH_WITH_HDF5)
  if(DEMSPH_HDF5_DIR)
    # a prefix, or a list of directories (Debian: /usr/include/hdf5/openmpi and
    # /usr/lib/x86_64-linux-gnu/hdf5/openmpi)
    find_path(DEMSPH_HDF5_INCLUDE hdf5.h PATHS ${DEMSPH_HDF5_DIR} PATH_SUFFIXES include
      NO_DEFAULT_PATH)
    find_library(DEMSPH_HDF5_LIBRARY hdf5 PATHS ${DEMSPH_HDF5_DIR} PATH_SUFFIXES lib
      NO_DEFAULT_PATH)
    set(_h5par FALSE)
    if(DEMSPH_HDF5_INCLUDE AND EXISTS "${DEMSPH_HDF5_INCLUDE}/H5pubconf.h")
      file(STRINGS "${DEMSPH_HDF5_INCLUDE}/H5pubconf.h" _h5par REGEX "define H5_HAVE_PARALLEL 1")
    endif()
    if(DEMSPH_HDF5_INCLUDE AND DEMSPH_HDF5_LIBRARY AND _h5par)
      set(DEMSPH_HAVE_HDF5 ON)
    endif()
  else()
    # FindHDF5 probes its C component with the C compiler
    include(CheckLanguage)
    check_language(C)
    if(CMAKE_C_COMPILER)
      enable_language(C)
      set(HDF5_PREFER_PARALLEL TRUE)
      find_package(HDF5 COMPONENTS C)
    endif()
    if(HDF5_FOUND AND HDF5_IS_PARALLEL)
      set(DEMSPH_HDF5_INCLUDE ${HDF5_INCLUDE_DIRS})
      # the HDF5 library itself (its own dependencies come with it as a shared library)
      if(HDF5_C_LIBRARY_hdf5)
        set(DEMSPH_HDF5_LIBRARY ${HDF5_C_LIBRARY_hdf5})
      else()
        set(DEMSPH_HDF5_LIBRARY ${HDF5_C_LIBRARIES})
      endif()
      set(DEMSPH_HAVE_HDF5 ON)
    endif()
  endif()
endif()
if(DEMSPH_HAVE_HDF5)
  message(STATUS "DEMSPH: dump h5 with parallel HDF5 ${DEMSPH_HDF5_LIBRARY}")
  target_compile_definitions(demsphplugin PRIVATE DEMSPH_HAVE_HDF5)
  target_include_directories(demsphplugin PRIVATE ${DEMSPH_HDF5_INCLUDE})
  target_link_libraries(demsphplugin PRIVATE ${DEMSPH_HDF5_LIBRARY})
  # dump h5 is entered in LAMMPS's dump style map by hand (the 4Feb2025 plugin loader has
  # no dump styles), so LAMMPS deletes its dumps after it dlclose()d the plugin: keep the
  # plugin mapped until exit
  if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
    target_link_options(demsphplugin PRIVATE "LINKER:-z,nodelete")
  endif()
else()
  get_target_property(_srcs demsphplugin SOURCES)
  list(FILTER _srcs EXCLUDE REGEX "dump_h5\\.cpp$")
  set_property(TARGET demsphplugin PROPERTY SOURCES ${_srcs})
  if(DEMSPH_WITH_HDF5)
    message(WARNING "DEMSPH: no parallel HDF5 found (Debian: apt install libhdf5-openmpi-dev, or "
      "-D DEMSPH_HDF5_DIR=/prefix): building without dump h5")
  endif()
endif()

install(TARGETS demsphplugin LIBRARY DESTINATION lib/lammps/plugins)

# unit tests of the stateless physics headers (no LAMMPS needed); run by tests/test_cpp_units.py
option(DEMSPH_BUILD_TESTS "Build the C++ unit tests of DEMSPH's pure functions" ON)
if(DEMSPH_BUILD_TESTS)
  add_executable(demsph_unit_tests ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/test_pure_functions.cpp)
  target_include_directories(demsph_unit_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/DEMSPH)
  enable_testing()
  add_test(NAME demsph_unit_tests COMMAND demsph_unit_tests)
endif()
