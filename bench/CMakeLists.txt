find_package(benchmark REQUIRED)
add_executable(isph_bench bench_kernels.cpp)
target_link_libraries(isph_bench PRIVATE isph_io benchmark::benchmark)
# The "hypre alone" benchmark calls hypre directly.
target_include_directories(isph_bench SYSTEM PRIVATE ${HYPRE_INCLUDE_DIR})
target_link_libraries(isph_bench PRIVATE ${HYPRE_LIBRARY} MPI::MPI_CXX)
# hypre on its own Laplacian, for what more MPI ranks buy on a machine (run under mpirun).
add_executable(hypre_laplacian hypre_laplacian.cpp)
target_include_directories(hypre_laplacian SYSTEM PRIVATE ${HYPRE_INCLUDE_DIR})
target_link_libraries(hypre_laplacian PRIVATE ${HYPRE_LIBRARY} MPI::MPI_CXX)
# Convergence tables of the verification cases (docs/verification.md, bench/verification.sh).
add_executable(verification_rates verification_rates.cpp)
target_link_libraries(verification_rates PRIVATE isph_io fmt::fmt)
# The speed of the fully nonlinear solitary wave, for bench/solitary_flat.sh.
add_executable(solitary_celerity solitary_celerity.cpp)
target_link_libraries(solitary_celerity PRIVATE isph_numerics)
