# The libFuzzer target over the case reader and builder (bench/fuzz.sh configures a clang
# build with the sanitizers into build-fuzz/; the libraries get -fsanitize=fuzzer-no-link).
add_executable(fuzz_case fuzz_case.cpp)
target_link_libraries(fuzz_case PRIVATE isph_io)
target_compile_options(fuzz_case PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_case PRIVATE -fsanitize=fuzzer)
