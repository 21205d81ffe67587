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
