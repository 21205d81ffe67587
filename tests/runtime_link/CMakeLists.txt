# What a robot's build sees of the controller runtime (docs/runtime.md):
# - runtime_only_c: a C99 program (-Wpedantic) linking cleggtune_runtime
#   alone (the shared library, itself linked with --no-undefined);
# - runtime_only_cxx17: a C++17 program including every public header of
#   the runtime and linking cleggtune_runtime alone.
# Both run under ctest.
add_executable(runtime_only_c runtime_only.c)
set_target_properties(runtime_only_c PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(runtime_only_c PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(runtime_only_c PRIVATE cleggtune_runtime m)
add_test(NAME Runtime.CProgramLinksOnlyTheRuntime COMMAND runtime_only_c)
set_tests_properties(Runtime.CProgramLinksOnlyTheRuntime PROPERTIES PASS_REGULAR_EXPRESSION "runtime ok")

add_executable(runtime_only_cxx17 runtime_only_cxx17.cc)
set_target_properties(runtime_only_cxx17 PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_compile_options(runtime_only_cxx17 PRIVATE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(runtime_only_cxx17 PRIVATE cleggtune_runtime)
add_test(NAME Runtime.Cxx17ProgramIncludesEveryRuntimeHeader COMMAND runtime_only_cxx17)
set_tests_properties(Runtime.Cxx17ProgramIncludesEveryRuntimeHeader PROPERTIES PASS_REGULAR_EXPRESSION "runtime ok")
