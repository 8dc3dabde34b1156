cmake_minimum_required(VERSION 3.25)
project(isph VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ISPH_BUILD_TESTS "Build the test suite" ON)
option(ISPH_BUILD_BENCH "Build the benchmarks" ON)
option(ISPH_BUILD_FUZZ "Build the libFuzzer target (clang only; bench/fuzz.sh)" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# hypre (BoomerAMG for large PPE systems): Debian ships no CMake config for it, and builds
# it with MPI, so MPI comes too (the solver initialises MPI itself; ppe.solver_ranks > 1 starts
# worker ranks of the same program, see src/numerics/isph/ppe/solver_ranks.hpp).
find_package(MPI REQUIRED COMPONENTS CXX)
find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre REQUIRED)
find_library(HYPRE_LIBRARY HYPRE REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
# No math function's errno is ever read, and no floating-point trap is ever enabled: saying so
# lets the compiler vectorise loops with square roots and divisions (the kernel pairs). Neither
# changes a computed value.
add_compile_options(-fno-math-errno -fno-trapping-math)
# The instruction set: "auto" compiles for x86-64-v3 (AVX2, FMA) when the machine that builds
# can run it, else for the compiler's default; any other value goes to -march= as it is, and
# an empty one keeps the compiler's default (a binary for any x86-64). The kernel loops run
# four lanes instead of two (docs/performance.md, fourteenth round). Results then differ from
# the generic build's by rounding, not bit for bit.
set(ISPH_ARCH "auto" CACHE STRING "-march= value; auto: x86-64-v3 where the build host runs it")
if(ISPH_ARCH STREQUAL "auto")
  # Not when cross-compiling (the test would run on the wrong machine, or not at all), nor
  # over a -march the caller gave in CMAKE_CXX_FLAGS.
  if(NOT CMAKE_CROSSCOMPILING AND NOT CMAKE_CXX_FLAGS MATCHES "-march=")
    include(CheckCXXSourceRuns)
    include(CMakePushCheckState)
    cmake_push_check_state()
    set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
    check_cxx_source_runs(
      "int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"x86-64-v3\") ? 0 : 1; }"
      ISPH_HOST_RUNS_X86_64_V3)
    cmake_pop_check_state()
    if(ISPH_HOST_RUNS_X86_64_V3)
      add_compile_options(-march=x86-64-v3)
    endif()
  endif()
elseif(NOT ISPH_ARCH STREQUAL "")
  add_compile_options(-march=${ISPH_ARCH})
endif()

# The layers, lowest first (docs/code-layout.md). Each has its own include root, src/<layer>,
# and links only the layers below it, so a header included against the order is not found.
# core: value types, parameters, errors (headers only).
add_library(isph_core INTERFACE)
target_include_directories(isph_core INTERFACE src/core)

# numerics: neighbours, SPH operators, walls, case builder, PPE assembly and Eigen's solvers,
# measurements.
add_library(isph_numerics
  src/numerics/isph/neighbours/neighbour_list.cpp
  src/numerics/isph/sph/kernel_pairs.cpp
  src/numerics/isph/sph/operators.cpp
  src/numerics/isph/boundary/walls.cpp
  src/numerics/isph/cases/builder.cpp
  src/numerics/isph/cases/solitary_wave.cpp
  src/numerics/isph/cases/stream_function_wave.cpp
  src/numerics/isph/cases/names.cpp
  src/numerics/isph/ppe/assembly.cpp
  src/numerics/isph/ppe/exact_projection.cpp
  src/numerics/isph/ppe/linear_solver.cpp
  src/numerics/isph/ppe/wall_tangent.cpp
  src/numerics/isph/diagnostics/measurements.cpp
  src/numerics/isph/diagnostics/wave_gauge.cpp
)
target_include_directories(isph_numerics PUBLIC src/numerics)
target_link_libraries(isph_numerics PUBLIC isph_core Eigen3::Eigen fmt::fmt OpenMP::OpenMP_CXX)

# hypre: the hypre solver (one rank or several) and the choice among all solvers. hypre's and
# MPI's headers are seen here only.
add_library(isph_hypre
  src/hypre/isph/hypre/parcsr.cpp
  src/hypre/isph/hypre/amg_reuse.cpp
  src/hypre/isph/hypre/amg_krylov.cpp
  src/hypre/isph/hypre/solver_ranks.cpp
  src/hypre/isph/hypre/hypre_solver.cpp
  src/hypre/isph/hypre/solver_choice.cpp
)
target_include_directories(isph_hypre PUBLIC src/hypre)
target_link_libraries(isph_hypre PUBLIC isph_numerics)
target_include_directories(isph_hypre SYSTEM PRIVATE ${HYPRE_INCLUDE_DIR})
target_link_libraries(isph_hypre PRIVATE ${HYPRE_LIBRARY} MPI::MPI_CXX)

# solver: the projection time step.
add_library(isph_solver
  src/solver/isph/solver/simulation.cpp
  src/solver/isph/solver/stabilisers.cpp
)
target_include_directories(isph_solver PUBLIC src/solver)
target_link_libraries(isph_solver PUBLIC isph_hypre)

# io: case files, outputs, runs, checkpoints.
add_library(isph_io
  src/io/isph/io/case_reader.cpp
  src/io/isph/io/writers.cpp
  src/io/isph/io/runner.cpp
  src/io/isph/io/preflight.cpp
  src/io/isph/io/output_folder.cpp
  src/io/isph/io/stop_request.cpp
  src/io/isph/io/checkpoint.cpp
  src/io/isph/io/resume.cpp
  src/io/isph/io/json_reader.cpp
)
target_include_directories(isph_io PUBLIC src/io)
target_compile_definitions(isph_io PUBLIC ISPH_VERSION="${PROJECT_VERSION}")
target_link_libraries(isph_io PUBLIC isph_solver tomlplusplus::tomlplusplus)

add_executable(isph app/main.cpp app/study.cpp)
target_link_libraries(isph PRIVATE isph_io CLI11::CLI11)
target_compile_definitions(isph PRIVATE ISPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(ISPH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(ISPH_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

if(ISPH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
