cmake_minimum_required(VERSION 3.25)
project(crushbench VERSION 0.1.0 LANGUAGES C CXX)

# Every executable lands at the top of the build folder: build/crushbench, build/bench_*, build/test_*.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CRUSHBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CRUSHBENCH_BENCHMARKS "Build the Google Benchmark programs" ON)
option(CRUSHBENCH_TESTS "Build the GoogleTest programs" ON)
option(CRUSHBENCH_APP "Build the crushbench command-line program" ON)
option(CRUSHBENCH_NIGHTLY_TEST "Add the validation_nightly test (the nightly tier, about 25 min on 2 cores)" OFF)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Warnings for our own code only (added per target below, not globally, so that
# third-party headers included as SYSTEM stay quiet).
set(CRUSHBENCH_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion -Wformat=2)

if(CRUSHBENCH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Tests too slow under the sanitizers (whole-scene runs of a minute in Release) skip themselves.
  add_compile_definitions(CRUSHBENCH_SANITIZED=1)
endif()

# ---------------------------------------------------------------- dependencies (all Debian packages)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
find_package(GSL REQUIRED)
find_package(Boost 1.74 REQUIRED)           # header-only parts: Graph, Math
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Qhull REQUIRED CONFIG)         # reentrant libqhull_r
find_package(ccd REQUIRED)
find_package(fcl REQUIRED)
# Bullet in its double-precision build (Debian ships both; the float64 libraries need BT_USE_DOUBLE_PRECISION).
find_path(BULLET_INCLUDE_DIR btBulletCollisionCommon.h PATH_SUFFIXES bullet REQUIRED)
find_library(BULLET_COLLISION_F64 BulletCollision-float64 REQUIRED)
find_library(BULLET_LINEARMATH_F64 LinearMath-float64 REQUIRED)
add_library(crush_bullet INTERFACE)
target_include_directories(crush_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIR})
target_compile_definitions(crush_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(crush_bullet INTERFACE ${BULLET_COLLISION_F64} ${BULLET_LINEARMATH_F64})
# Siconos numerics: the Debian package's CMake config is awkward (folder siconos-4.5.0); include paths:
# docs/reference_codes.md.
find_path(SICONOS_NUMERICS_INCLUDE_DIR fc3d_Solvers.h PATH_SUFFIXES siconos/numerics REQUIRED)
find_library(SICONOS_NUMERICS_LIB siconos_numerics REQUIRED)
get_filename_component(SICONOS_INCLUDE_DIR ${SICONOS_NUMERICS_INCLUDE_DIR} DIRECTORY)
add_library(crush_siconos INTERFACE)
target_include_directories(crush_siconos SYSTEM INTERFACE ${SICONOS_INCLUDE_DIR} ${SICONOS_NUMERICS_INCLUDE_DIR})
target_link_libraries(crush_siconos INTERFACE ${SICONOS_NUMERICS_LIB})
# FCLIB reader (HDF5).
find_path(FCLIB_INCLUDE_DIR fclib.h REQUIRED)
find_library(FCLIB_LIB fclib REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C HL)
add_library(crush_fclib INTERFACE)
target_include_directories(crush_fclib SYSTEM INTERFACE ${FCLIB_INCLUDE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(crush_fclib INTERFACE ${FCLIB_LIB} ${HDF5_C_LIBRARIES} ${HDF5_HL_LIBRARIES})

# SuiteSparse KLU and UMFPACK (libsuitesparse-dev): the sparse LUs of prox Newton's Alart-Curnier systems (KLU
# where the factors stay sparse, UMFPACK where they fill in; measured against each other and Eigen's SparseLU:
# README, "The contact solve"), and CHOLMOD: the supernodal Cholesky of its augmented Lagrangian steps where
# Eigen's SimplicialLDLT fills in.
find_path(KLU_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(KLU_LIB klu REQUIRED)
find_library(UMFPACK_LIB umfpack REQUIRED)
find_library(CHOLMOD_LIB cholmod REQUIRED)
find_library(BTF_LIB btf REQUIRED)
find_library(AMD_LIB amd REQUIRED)
find_library(COLAMD_LIB colamd REQUIRED)
find_library(SUITESPARSECONFIG_LIB suitesparseconfig REQUIRED)
add_library(crush_klu INTERFACE)
target_include_directories(crush_klu SYSTEM INTERFACE ${KLU_INCLUDE_DIR})
target_link_libraries(crush_klu INTERFACE ${KLU_LIB} ${UMFPACK_LIB} ${CHOLMOD_LIB} ${BTF_LIB} ${AMD_LIB} ${COLAMD_LIB} ${SUITESPARSECONFIG_LIB})

# Debian's python (with python3-vtk9, matplotlib, numpy) lives at /usr/bin/python3; the first python3 on PATH may not.
find_program(CRUSHBENCH_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

include(cmake/CrushModule.cmake)

# ---------------------------------------------------------------- libraries
# solver/: the in-house NSCD breakage solver, no I/O inside.
crush_module(solver_common    solver/common    DEPS Eigen3::Eigen)
crush_module(solver_geometry  solver/geometry  DEPS solver_common Qhull::qhull_r)
crush_module(solver_contact   solver/contact   DEPS solver_geometry OpenMP::OpenMP_CXX)
crush_module(solver_dynamics  solver/dynamics  DEPS solver_contact OpenMP::OpenMP_CXX crush_klu ${CMAKE_DL_LIBS})
crush_module(solver_breakage  solver/breakage  DEPS solver_dynamics)
crush_module(solver_scene     solver/scene     DEPS solver_breakage)
add_library(crush_solver INTERFACE)
target_link_libraries(crush_solver INTERFACE solver_scene solver_breakage solver_dynamics solver_contact
                      solver_geometry solver_common)
# reference/: adapters to FCL, libccd, Bullet, Siconos; the exact oracle.
crush_module(crush_reference  reference       DEPS crush_solver fcl ccd crush_bullet crush_siconos crush_fclib Qhull::qhull_r)
# validation/: statistics on GSL, validation cases.
crush_module(crush_validation validation      DEPS crush_solver GSL::gsl Boost::boost)
# app/io: writers, scene files, command-line helpers (outside solver/).
crush_module(crush_io         app/io          DEPS crush_solver nlohmann_json::nlohmann_json PkgConfig::TOMLPP)

# ---------------------------------------------------------------- programs
if(CRUSHBENCH_APP)
  file(GLOB CRUSH_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/app/*.cpp)
  add_executable(crushbench ${CRUSH_APP_SOURCES})
  target_compile_options(crushbench PRIVATE ${CRUSHBENCH_WARNINGS})
  target_compile_definitions(crushbench PRIVATE CRUSHBENCH_VERSION="${PROJECT_VERSION}"
    CRUSHBENCH_DATA_DIR="${CMAKE_SOURCE_DIR}/data" CRUSHBENCH_PYTHON_EXE="${CRUSHBENCH_PYTHON}")
  target_link_libraries(crushbench PRIVATE crush_io crush_reference crush_validation crush_solver
                        CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()

# --- MPI (ensemble) ---
# Debian's Open MPI (libopenmpi-dev, openmpi-bin). app/io/ensemble_runner.cpp calls MPI, but only when the
# process was started by mpirun (plain runs never call MPI_Init), so every crush_io user links it.
find_package(MPI REQUIRED COMPONENTS CXX)
target_link_libraries(crush_io PUBLIC MPI::MPI_CXX)
if(CRUSHBENCH_APP)
  target_link_libraries(crushbench PRIVATE MPI::MPI_CXX)
endif()
# --- end MPI (ensemble) ---

if(CRUSHBENCH_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # One Google Benchmark program per folder of benchmarks/ (bench_contact, bench_nscd, bench_scene, ...);
  # every .cpp in the folder registers its own benchmarks, so helpers can add files without edits here.
  file(GLOB CRUSH_BENCH_DIRS LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/benchmarks/*)
  foreach(dir ${CRUSH_BENCH_DIRS})
    get_filename_component(name ${dir} NAME)
    if(IS_DIRECTORY ${dir} AND NOT name STREQUAL "results")
      file(GLOB srcs CONFIGURE_DEPENDS ${dir}/*.cpp)
      if(srcs)
        add_executable(bench_${name} ${srcs})
        target_compile_options(bench_${name} PRIVATE ${CRUSHBENCH_WARNINGS})
        target_compile_definitions(bench_${name} PRIVATE CRUSHBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
        target_link_libraries(bench_${name} PRIVATE crush_reference crush_validation crush_io crush_solver
                              benchmark::benchmark benchmark::benchmark_main)
      endif()
    endif()
  endforeach()
endif()

if(CRUSHBENCH_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test program per folder of tests/ (test_geometry, test_contact, ...), so a folder under
  # construction never breaks the others' build.
  file(GLOB CRUSH_TEST_DIRS LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/tests/*)
  foreach(dir ${CRUSH_TEST_DIRS})
    if(IS_DIRECTORY ${dir})
      get_filename_component(name ${dir} NAME)
      file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${dir}/*_test.cpp)
      if(srcs)
        add_executable(test_${name} ${srcs})
        target_compile_options(test_${name} PRIVATE ${CRUSHBENCH_WARNINGS})
        target_include_directories(test_${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
        target_compile_definitions(test_${name} PRIVATE
          CRUSHBENCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
          CRUSHBENCH_BINARY_DIR="${CMAKE_BINARY_DIR}"
          CRUSHBENCH_PYTHON="${CRUSHBENCH_PYTHON}")
        # Each test program links only the layer it tests, so one folder's work in progress never
        # breaks another folder's build.
        if(name STREQUAL "common")
          set(test_deps solver_common)
        elseif(name STREQUAL "geometry")
          set(test_deps solver_geometry)
        elseif(name STREQUAL "contact")
          set(test_deps solver_contact)
        elseif(name STREQUAL "breakage")
          set(test_deps solver_breakage)
        elseif(name STREQUAL "validation")
          set(test_deps crush_validation)
        elseif(name STREQUAL "scene")
          set(test_deps crush_io crush_solver)
        elseif(name STREQUAL "dynamics")
          set(test_deps crush_solver)
        elseif(name STREQUAL "reference")
          set(test_deps crush_reference)
        else()
          set(test_deps crush_io crush_reference crush_validation crush_solver)
        endif()
        target_link_libraries(test_${name} PRIVATE ${test_deps} GTest::gtest GTest::gtest_main)
        if(name STREQUAL "app" AND TARGET crushbench)
          add_dependencies(test_${name} crushbench)
          target_link_libraries(test_${name} PRIVATE nlohmann_json::nlohmann_json)
        endif()
        gtest_discover_tests(test_${name} PROPERTIES LABELS "unit;${name}" DISCOVERY_TIMEOUT 60)
      endif()
    endif()
  endforeach()
  # The CI tier of the validation (issue: label validation-ci), not part of the sanitizer run.
  if(TARGET crushbench AND NOT CRUSHBENCH_SANITIZE)
    add_test(NAME validation_ci
             COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-validation ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/validation-ci)
    set_tests_properties(validation_ci PROPERTIES LABELS "validation-ci" TIMEOUT 1500)
    # The nightly tier against data/published/expected_nightly.toml: about 25 min on 2 cores under mpirun, so it
    # is added only on request (-DCRUSHBENCH_NIGHTLY_TEST=ON), never in the README's test command.
    if(CRUSHBENCH_NIGHTLY_TEST)
      find_program(CRUSHBENCH_MPIRUN NAMES mpirun)
      set(launch "")
      if(CRUSHBENCH_MPIRUN)
        set(launch "${CRUSHBENCH_MPIRUN} --oversubscribe -n 2")
      endif()
      add_test(NAME validation_nightly
               COMMAND ${CMAKE_SOURCE_DIR}/scripts/check-validation ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/validation-nightly
                       ${CMAKE_SOURCE_DIR}/data/published/expected_nightly.toml nightly)
      set_tests_properties(validation_nightly PROPERTIES LABELS "validation-nightly" TIMEOUT 7200
                           ENVIRONMENT "CRUSHBENCH_LAUNCH=${launch}")
    endif()
  endif()
endif()
