cmake_minimum_required(VERSION 3.25)
project(archdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O3 without -ffast-math: the step must give the same bits on every rank count (docs/parallel.md).
# -ffp-contract=off: no fused multiply-adds, so every instruction set gives the same bits (an FMA
# rounds once where a multiply then an add rounds twice); -O3 and x86-64-v3 only change how the same
# IEEE operations are scheduled and vectorised (docs/performance.md, "Session 20").
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-ffp-contract=off)
# -fno-trapping-math: nothing here enables or tests floating-point exceptions (NaN and instability are
# found by value), so the compiler may evaluate both sides of a select; that lets loops with
# conditions vectorise (the damping sums' exact integer sum, ExactSum::observe_and_add). It changes no
# value: every operation is still the IEEE one, in the default rounding mode.
add_compile_options(-fno-trapping-math)
# -fno-math-errno: nothing reads errno after a math call; with errno a square root is a call on the
# (never taken) negative path, which keeps every loop with a square root scalar.
add_compile_options(-fno-math-errno)
# The widest of x86-64-v4 (AVX-512 F/BW/CD/DQ/VL) and x86-64-v3 (AVX2, FMA, BMI2; 2013 on) that the
# building machine runs. v3: 5-8 % faster steps on the Prestwood cases (wider vector loads and stores,
# more registers); v4 on top: 4-8 % (masked loops vectorise, packed double-to-int64 conversions;
# docs/performance.md "Session 21"). Same bits on all three (no contraction, IEEE square roots and
# divisions). ARCHDEM_ARCH=baseline for a binary that must run on older x86-64, =x86-64-v3 or
# =x86-64-v4 to force one, =auto (default) to ask the building CPU.
set(ARCHDEM_ARCH "auto" CACHE STRING "auto | baseline | x86-64-v3 | x86-64-v4")
if(ARCHDEM_ARCH STREQUAL "auto" AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT ARCHDEM_FUZZ)
  include(CheckCXXSourceRuns)
  foreach(level x86-64-v4 x86-64-v3)
    string(REPLACE "-" "_" var "ARCHDEM_HOST_${level}")
    string(TOUPPER "${var}" var)
    set(CMAKE_REQUIRED_FLAGS "-march=${level}")
    check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"${level}\") ? 0 : 1; }"
                          ${var})
    unset(CMAKE_REQUIRED_FLAGS)
    if(${var})
      add_compile_options(-march=${level})
      message(STATUS "archdem: -march=${level}")
      break()
    endif()
  endforeach()
elseif(ARCHDEM_ARCH MATCHES "^x86-64-v[34]$")
  add_compile_options(-march=${ARCHDEM_ARCH})
elseif(NOT ARCHDEM_ARCH STREQUAL "baseline" AND NOT ARCHDEM_ARCH STREQUAL "auto")
  message(FATAL_ERROR "ARCHDEM_ARCH must be auto, baseline, x86-64-v3 or x86-64-v4, not '${ARCHDEM_ARCH}'")
endif()
# Link-time optimisation: the per-step kernels call across files (the contact law from the contact
# kernel, the Mohr-Coulomb return from the zone kernel); inlined, 5 % faster steps. Same bits (the
# same operations, no contraction). Off for the sanitizer and fuzz builds, which only test.
option(ARCHDEM_LTO "Link-time optimisation of Release builds" ON)
if(ARCHDEM_LTO AND CMAKE_BUILD_TYPE STREQUAL "Release" AND NOT ARCHDEM_SANITIZE AND NOT ARCHDEM_FUZZ)
  include(CheckIPOSupported)
  check_ipo_supported(RESULT ARCHDEM_IPO_OK OUTPUT ARCHDEM_IPO_MSG LANGUAGES CXX)
  if(ARCHDEM_IPO_OK)
    set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ON)
    # GCC 12 at -O3 warns at the LTO link about std::string copies in libstdc++'s char_traits.h with a
    # bound no string has (a false positive of its range analysis): not ours, and it buried real warnings.
    add_link_options(-Wno-stringop-overflow)
  else()
    message(STATUS "no link-time optimisation: ${ARCHDEM_IPO_MSG}")
  endif()
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ARCHDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(ARCHDEM_SANITIZE)
  # -fno-sanitize-recover: a UBSan finding fails the test instead of printing and going on.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()
# libFuzzer targets (fuzz/*.cpp), clang only (docs/robustness.md). Every object gets the fuzzer's
# coverage instrumentation and ASan+UBSan; only the fuzz executables link libFuzzer's main.
option(ARCHDEM_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(ARCHDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ARCHDEM_FUZZ needs clang: cmake -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ ...")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies, all from Debian 12 packages (scripts/install-deps.sh) ---
find_package(MPI REQUIRED COMPONENTS C)
set(HDF5_PREFER_PARALLEL TRUE)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "archdem needs the parallel (Open MPI) HDF5: apt-get install libhdf5-openmpi-dev")
endif()
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_library(METIS_LIBRARY metis REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(GTest REQUIRED)

# --- the library: every .cpp under src/ except the thin mains in src/app ---
file(GLOB_RECURSE ARCHDEM_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/*.cpp)
list(FILTER ARCHDEM_SOURCES EXCLUDE REGEX "/src/app/")
add_library(archdem STATIC ${ARCHDEM_SOURCES})
target_include_directories(archdem PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(archdem PRIVATE -Wall -Wextra)
target_include_directories(archdem SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS} ${METIS_INCLUDE_DIR})
target_compile_definitions(archdem PRIVATE ${HDF5_DEFINITIONS} ARCHDEM_VERSION="${PROJECT_VERSION}")
# The files that use CGAL (src/geometry/, the case build).
file(GLOB ARCHDEM_CGAL_USERS ${PROJECT_SOURCE_DIR}/src/geometry/*.cpp)
if(ARCHDEM_SANITIZE OR ARCHDEM_FUZZ)
  # CGAL's arrangement iterators cast list nodes to the derived face type before it is fully that
  # type (CGAL/Arrangement_2/Arrangement_2_iterators.h:458), which UBSan's vptr check reports. Not
  # our code and harmless in practice: vptr off for the three files that use CGAL, on elsewhere.
  set_source_files_properties(${ARCHDEM_CGAL_USERS} PROPERTIES COMPILE_OPTIONS -fno-sanitize=vptr)
endif()
target_link_libraries(archdem PUBLIC MPI::MPI_C ${HDF5_C_LIBRARIES} ${METIS_LIBRARY}
                      PRIVATE Eigen3::Eigen CGAL::CGAL PkgConfig::TOMLPP)
# CGAL's target adds -frounding-math to every file of the library: its interval arithmetic switches the
# rounding mode. Only src/geometry/ uses CGAL (when a case is built, never in a step, and CGAL restores
# the mode), so the other files are compiled for the default rounding mode, the one they run in. Same
# values; but under -frounding-math a square root depends on the mode, i.e. on global state, and no
# loop with one vectorises (the ring roundings of the contact update).
set(ARCHDEM_CGAL_FREE ${ARCHDEM_SOURCES})
list(REMOVE_ITEM ARCHDEM_CGAL_FREE ${ARCHDEM_CGAL_USERS})
set_property(SOURCE ${ARCHDEM_CGAL_FREE} APPEND PROPERTY COMPILE_OPTIONS -fno-rounding-math)

# --- thin executables ---
foreach(app archdem-mpi archdem-build archdem-bench)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/app/${app}.cpp)
    add_executable(${app} src/app/${app}.cpp)
    target_link_libraries(${app} PRIVATE archdem)
    target_include_directories(${app} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_definitions(${app} PRIVATE ARCHDEM_VERSION="${PROJECT_VERSION}")
  endif()
endforeach()

# --- tests ---
enable_testing()
if(ARCHDEM_FUZZ AND EXISTS ${PROJECT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()
include(GoogleTest)
add_subdirectory(tests)
