# Tests split by what they need (after Magnum's *Test vs *GLTest):
#   tests/<module>_test.cpp      CPU only, link the library
#   tests/gl/<name>_gltest.cpp   need an OpenGL context (headless EGL; Mesa's llvmpipe in CI)
#   tests/cli/*.sh               drive the treesway program as a user would
find_package(GTest REQUIRED)
include(GoogleTest)

set(TREESWAY_TEST_ENV "TREESWAY_CLI=$<TARGET_FILE:treesway_cli>;TREESWAY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

file(GLOB CPU_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(src ${CPU_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE treesway GTest::gtest_main treesway_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}
                             ${PROJECT_SOURCE_DIR}/testing)
  target_compile_definitions(${name} PRIVATE TREESWAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} treesway_cli)
  set(labels cpu)
  set(timeout 900)
  if(name MATCHES "soak")
    set(labels slow)  # long-run tests; the sanitizer build runs them shortened. One label: a
                      # list would split in PROPERTIES like ENVIRONMENT did (see below).
    set(timeout 2400)
  elseif(name STREQUAL "parallel_test")
    set(timeout 120)  # a lost wakeup in the thread pool hangs; fail in 2 minutes instead of 15
  endif()
  # One variable only: gtest_discover_tests writes PROPERTIES out as a flat list, so a two-item
  # ENVIRONMENT split into ENVIRONMENT TREESWAY_CLI=... plus a bogus property named
  # "TREESWAY_SOURCE_DIR=..." that swallowed LABELS, and the labels and timeouts below were
  # never set (ctest -L cpu found no tests). These programs get TREESWAY_SOURCE_DIR compiled in.
  gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "TREESWAY_CLI=$<TARGET_FILE:treesway_cli>"
                       LABELS "${labels}" TIMEOUT ${timeout} DISCOVERY_TIMEOUT 60)
endforeach()

if(TREESWAY_BUILD_RENDER)
  file(GLOB GL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gl/*_gltest.cpp)
  foreach(src ${GL_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE treesway_render GTest::gtest_main treesway_warnings PkgConfig::EPOXY)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR} /usr/include/stb)
    target_compile_definitions(${name} PRIVATE TREESWAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} treesway_cli)
    # One ENVIRONMENT item, as above, or the list would split and swallow LABELS and TIMEOUT.
    gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "TREESWAY_CLI=$<TARGET_FILE:treesway_cli>"
                         LABELS gl TIMEOUT 900 DISCOVERY_TIMEOUT 60)
  endforeach()
endif()

# The library example of docs/api.md, built and run as a user would.
add_executable(example_simulate ${PROJECT_SOURCE_DIR}/examples/simulate/simulate.cpp)
target_link_libraries(example_simulate PRIVATE treesway treesway_warnings)
add_test(NAME example_simulate COMMAND example_simulate)
set_tests_properties(example_simulate PROPERTIES LABELS cpu TIMEOUT 300)

# Command-line tests: each script gets the program's path and exits non-zero on failure.
file(GLOB CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(script ${CLI_TESTS})
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME cli_${name} COMMAND bash ${script} $<TARGET_FILE:treesway_cli> ${PROJECT_SOURCE_DIR})
  set(env "${TREESWAY_TEST_ENV}")
  if(name STREQUAL "view_xvfb")
    # Mesa's GLX driver keeps a few small allocations until exit and is unloaded before
    # LeakSanitizer looks, so they show as leaks in an "<unknown module>" that no suppression
    # can name. The viewer is still checked for every other sanitizer error.
    list(APPEND env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  set_tests_properties(cli_${name} PROPERTIES LABELS cli ENVIRONMENT "${env}" SKIP_RETURN_CODE 77)
endforeach()

# The installed package works for a consumer: install into a scratch prefix, then build and
# run examples/consumer against it with find_package(treesway).
if(NOT TREESWAY_SANITIZE)  # the consumer links the installed library without the sanitizer runtime
add_test(NAME install_and_consume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR}
                 $<IF:$<BOOL:${TREESWAY_BUILD_RENDER}>,1,0>)
set_tests_properties(install_and_consume PROPERTIES LABELS cli TIMEOUT 600)
endif()

# The module graph is a DAG (docs/architecture.md): no #include against the order, and the
# check itself rejects a planted violation (so it cannot pass by finding nothing).
add_test(NAME module_order COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
         -P ${PROJECT_SOURCE_DIR}/cmake/check_module_order.cmake)
add_test(NAME module_order_rejects_violation COMMAND ${CMAKE_COMMAND}
         -DROOT=${CMAKE_CURRENT_SOURCE_DIR}/data/module_order_violation
         -P ${PROJECT_SOURCE_DIR}/cmake/check_module_order.cmake)
set_tests_properties(module_order module_order_rejects_violation PROPERTIES LABELS cpu)
set_tests_properties(module_order_rejects_violation PROPERTIES
                     PASS_REGULAR_EXPRESSION "src/core/bad.h: #include .treesway/sim/scene.h.: module core may not")
