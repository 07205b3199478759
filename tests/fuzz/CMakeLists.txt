# The loader's libFuzzer target (ROTERR_BUILD_FUZZ, clang only). Every
# target of the build is compiled with -fsanitize=fuzzer-no-link,address,
# undefined (top-level CMakeLists.txt); this one links libFuzzer's main.
add_executable(loader_fuzz loader_fuzz.cc)
target_link_libraries(loader_fuzz PRIVATE roterr::diagrams roterr_warnings)
target_link_options(loader_fuzz PRIVATE -fsanitize=fuzzer)
