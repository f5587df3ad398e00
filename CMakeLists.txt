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
# IEEE operations are scheduled and vectorised (docs/performance.md measures each flag).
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
# docs/performance.md). Same bits on all three (no contraction, IEEE square roots and divisions).
# ARCHDEM_ARCH=baseline for a binary that must run on older x86-64, =x86-64-v3 or =x86-64-v4 to
# force one, =auto (default) to ask the building CPU.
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

# --- the library: one static library per layer, archdem_<layer> from src/<layer>/ ---
# A layer links (PUBLIC) only the layers it may use. All layers share the include paths src/ and
# include/, so tests/layering/check_layers.py (ctest unit.layering) checks every #include of src/ and
# include/ against the same table. Directly below each layer:
#   core      types, the model, fixed point, exact sums, the Communicator interface
#   physics   the contact and zone laws, the kernels, energies                       -> core
#   contact   contact detection and geometry                                           -> physics
#   solver    the step, stages, stage policies, histories, hinges                      -> contact
#   geometry  polygons, meshes, Voronoi blocks: the only CGAL user                     -> core
#   build     case descriptions, the bridge generator, writing the case file           -> geometry io
#   io        case files, checkpoints, results files, summaries                        -> solver
#   parallel  decomposition, halo exchange, run output: the only MPI user              -> io
#   run       the run driver of archdem-mpi, the bench of archdem-bench  -> parallel io solver build
set(ARCHDEM_LAYERS core physics contact solver geometry build io parallel run)
set(ARCHDEM_LAYER_USES_core "")
set(ARCHDEM_LAYER_USES_physics core)
set(ARCHDEM_LAYER_USES_contact physics)
set(ARCHDEM_LAYER_USES_solver contact)
set(ARCHDEM_LAYER_USES_geometry core)
set(ARCHDEM_LAYER_USES_build geometry io)
set(ARCHDEM_LAYER_USES_io solver)
set(ARCHDEM_LAYER_USES_parallel io)
set(ARCHDEM_LAYER_USES_run parallel io solver build)
# Every directory of src/ is a layer or the thin mains of src/app: a new directory needs a row above.
file(GLOB ARCHDEM_SRC_DIRS LIST_DIRECTORIES true RELATIVE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/src/*)
foreach(dir ${ARCHDEM_SRC_DIRS})
  if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/src/${dir} AND NOT dir STREQUAL "app" AND NOT dir IN_LIST ARCHDEM_LAYERS)
    message(FATAL_ERROR "src/${dir} is not a layer: add it to ARCHDEM_LAYERS in CMakeLists.txt")
  endif()
endforeach()

# HDF5 for the layers that read and write HDF5 files (io; parallel for the MPI-IO file access) and for
# the tests and fuzz targets that edit case files. The parallel HDF5's H5public.h includes <mpi.h>
# itself, so these need MPI's include directories to compile, although only src/parallel calls MPI.
add_library(archdem_hdf5 INTERFACE)
target_include_directories(archdem_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS}
                           $<TARGET_PROPERTY:MPI::MPI_C,INTERFACE_INCLUDE_DIRECTORIES>)
target_compile_definitions(archdem_hdf5 INTERFACE ${HDF5_DEFINITIONS})
target_link_libraries(archdem_hdf5 INTERFACE ${HDF5_C_LIBRARIES})

# archdem_<layer>: every .cpp under src/<layer>/ (globbed at each build, so new files are picked up).
function(archdem_add_layer layer)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${layer}/*.cpp)
  if(NOT sources)
    return()  # a directory begun with headers only: no library yet
  endif()
  add_library(archdem_${layer} STATIC ${sources})
  target_include_directories(archdem_${layer} PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_options(archdem_${layer} PRIVATE -Wall -Wextra)
  target_compile_definitions(archdem_${layer} PRIVATE ARCHDEM_VERSION="${PROJECT_VERSION}")
  foreach(used ${ARCHDEM_LAYER_USES_${layer}})
    target_link_libraries(archdem_${layer} PUBLIC archdem_${used})
  endforeach()
  if(NOT layer STREQUAL "geometry")
    # CGAL's target adds -frounding-math to the files that use it: its interval arithmetic switches
    # the rounding mode. Only src/geometry/ uses CGAL (when a case is built, never in a step, and CGAL
    # restores the mode); every other layer is compiled for the default rounding mode, the one it runs
    # in, stated here so that CGAL's options reaching a layer cannot change it. Same values; but under
    # -frounding-math a square root depends on the mode, i.e. on global state, and no loop with one
    # vectorises (the ring roundings of the contact update).
    target_compile_options(archdem_${layer} PRIVATE -fno-rounding-math)
  endif()
endfunction()
foreach(layer ${ARCHDEM_LAYERS})
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/${layer})  # a layer without its directory has no library
    archdem_add_layer(${layer})
  endif()
endforeach()
# Each third-party library on the layers that use it, PRIVATE, so that its include directories and
# options do not reach the layers above. MPI on parallel alone: core, physics, contact, solver,
# geometry and build never get MPI's include directories, so an #include <mpi.h> there does not
# compile; io gets them only for HDF5's headers (archdem_hdf5).
target_link_libraries(archdem_geometry PRIVATE Eigen3::Eigen CGAL::CGAL)
if(ARCHDEM_SANITIZE OR ARCHDEM_FUZZ)
  # CGAL's arrangement iterators cast list nodes to the derived face type before it is fully that
  # type (CGAL/Arrangement_2/Arrangement_2_iterators.h:458), which UBSan's vptr check reports. Not
  # our code and harmless in practice: vptr off for src/geometry/, the files that use CGAL, on elsewhere.
  target_compile_options(archdem_geometry PRIVATE -fno-sanitize=vptr)
endif()
target_link_libraries(archdem_build PRIVATE PkgConfig::TOMLPP)
target_link_libraries(archdem_io PRIVATE archdem_hdf5)
target_include_directories(archdem_parallel SYSTEM PRIVATE ${METIS_INCLUDE_DIR})
target_link_libraries(archdem_parallel PRIVATE MPI::MPI_C archdem_hdf5 ${METIS_LIBRARY})

# archdem: all layers, for the tests and fuzz targets.
add_library(archdem INTERFACE)
foreach(layer ${ARCHDEM_LAYERS})
  if(TARGET archdem_${layer})
    target_link_libraries(archdem INTERFACE archdem_${layer})
  endif()
endforeach()

# --- thin executables, each linking the layers it uses ---
# The mains read the command line and call one entry point: run_case and the bench in src/run, the
# build command in src/build.
set(ARCHDEM_APP_USES_archdem-mpi run)
set(ARCHDEM_APP_USES_archdem-bench run)
set(ARCHDEM_APP_USES_archdem-build build)
foreach(app archdem-mpi archdem-build archdem-bench)
  if(EXISTS ${PROJECT_SOURCE_DIR}/src/app/${app}.cpp)
    add_executable(${app} src/app/${app}.cpp)
    foreach(used ${ARCHDEM_APP_USES_${app}})
      target_link_libraries(${app} PRIVATE archdem_${used})
    endforeach()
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
