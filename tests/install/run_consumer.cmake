# Installs the built tree into a scratch prefix, then configures, builds and
# runs a tiny project that uses find_package(cleggtune) and links
# cleggtune::cleggtune. Run by ctest (Install.ConsumerFindsPackage).
set(prefix ${BINARY_DIR}/install-test/prefix)
set(consumer_build ${BINARY_DIR}/install-test/consumer)
file(REMOVE_RECURSE ${BINARY_DIR}/install-test)

execute_process(COMMAND ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix}
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
# The generated bash completion is installed where bash-completion looks.
if(NOT EXISTS ${prefix}/share/bash-completion/completions/cleggtune)
  message(FATAL_ERROR "cmake --install did not install share/bash-completion/completions/cleggtune")
endif()
file(READ ${prefix}/share/bash-completion/completions/cleggtune completion)
if(NOT completion MATCHES "complete -F _cleggtune cleggtune")
  message(FATAL_ERROR "the installed completion script is not the generated one")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/consumer
                        -B ${consumer_build} -DCMAKE_PREFIX_PATH=${prefix}
                        -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the consumer failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${consumer_build} -j2 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the consumer failed: ${rc}")
endif()
execute_process(COMMAND ${consumer_build}/consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message(STATUS "consumer printed: ${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the consumer failed: ${rc}")
endif()
if(NOT out MATCHES "ok IAE=0\\.2")
  message(FATAL_ERROR "unexpected consumer output: ${out}")
endif()

# The runtime alone: find_package(cleggtune_runtime), shared and static.
set(runtime_build ${BINARY_DIR}/install-test/runtime_consumer)
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/install/runtime_consumer
                        -B ${runtime_build} -DCMAKE_PREFIX_PATH=${prefix}
                        -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configuring the runtime consumer failed: ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${runtime_build} -j2 RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "building the runtime consumer failed: ${rc}")
endif()
foreach(program runtime_consumer runtime_consumer_static)
  execute_process(COMMAND ${runtime_build}/${program} RESULT_VARIABLE rc OUTPUT_VARIABLE out)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "runtime ok")
    message(FATAL_ERROR "${program} failed (${rc}): ${out}")
  endif()
endforeach()
# The pkg-config file points into the installed tree.
find_program(PKG_CONFIG_EXECUTABLE pkg-config)
if(PKG_CONFIG_EXECUTABLE)
  set(ENV{PKG_CONFIG_PATH} ${prefix}/lib/pkgconfig)
  execute_process(COMMAND ${PKG_CONFIG_EXECUTABLE} --cflags --libs cleggtune_runtime
                  RESULT_VARIABLE rc OUTPUT_VARIABLE flags OUTPUT_STRIP_TRAILING_WHITESPACE)
  if(NOT rc EQUAL 0 OR NOT flags MATCHES "-lcleggtune_runtime")
    message(FATAL_ERROR "pkg-config cleggtune_runtime failed (${rc}): ${flags}")
  endif()
  separate_arguments(flag_list UNIX_COMMAND "${flags}")
  execute_process(COMMAND cc -std=c99 ${SOURCE_DIR}/tests/install/runtime_consumer/main.c ${flag_list} -lm
                          -Wl,-rpath,${prefix}/lib -o ${runtime_build}/pkg_config_consumer
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "cc with pkg-config's flags failed: ${err}")
  endif()
  execute_process(COMMAND ${runtime_build}/pkg_config_consumer RESULT_VARIABLE rc OUTPUT_VARIABLE out)
  if(NOT rc EQUAL 0 OR NOT out MATCHES "runtime ok")
    message(FATAL_ERROR "the pkg-config consumer failed (${rc}): ${out}")
  endif()
endif()
