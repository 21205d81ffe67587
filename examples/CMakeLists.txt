# The C API's examples (docs/runtime.md), built and run by ctest: the paper's
# closed loop against a tiny kinematic platform, from C and from Python's
# ctypes, on the paper's study.
add_executable(paper_loop paper_loop.c)
set_target_properties(paper_loop PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(paper_loop PRIVATE -Wall -Wextra -Wpedantic $<$<BOOL:${CLEGGTUNE_WERROR}>:-Werror>)
target_link_libraries(paper_loop PRIVATE cleggtune_c m)

# Both print one line per controller; the Python script runs the same plant
# with the same floating-point operations, so it prints the same numbers.
set(CLEGGTUNE_EXAMPLE_OUTPUT "SMC: IAE [0-9.]+ m s over 4000 samples\nSMC\\+Clegg: IAE [0-9.]+ m s over 4000 samples")
add_test(NAME Example.CProgramRunsThePaperLoop
         COMMAND paper_loop studies/paper.yaml SMC SMC+Clegg
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(Example.CProgramRunsThePaperLoop PROPERTIES
                     PASS_REGULAR_EXPRESSION "${CLEGGTUNE_EXAMPLE_OUTPUT}" TIMEOUT 120)

find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME Example.PythonCtypesRunsThePaperLoop
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/paper_loop.py
                   $<TARGET_FILE:cleggtune_c> studies/paper.yaml SMC SMC+Clegg
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(Example.PythonCtypesRunsThePaperLoop PROPERTIES
                       PASS_REGULAR_EXPRESSION "${CLEGGTUNE_EXAMPLE_OUTPUT}" TIMEOUT 120)
else()
  # No python3 on this machine: the test is reported as skipped, not failed.
  add_test(NAME Example.PythonCtypesRunsThePaperLoop
           COMMAND ${CMAKE_COMMAND} -E echo "python3 not found: skipped")
  set_tests_properties(Example.PythonCtypesRunsThePaperLoop PROPERTIES SKIP_REGULAR_EXPRESSION "skipped")
endif()
