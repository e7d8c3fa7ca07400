find_package(GTest REQUIRED)
include(GoogleTest)

# *_test.cpp need no GL; *_gltest.cpp need a headless context and carry the ctest label "gl".
file(GLOB CPU_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
file(GLOB GL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_gltest.cpp)
# The bench runs the whole tool several times: its own executable and label (tests below).
list(REMOVE_ITEM GL_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_gltest.cpp)

add_library(cubetrace_testsupport STATIC testsupport/gl_fixture.cpp testsupport/temp_dir.cpp
  testsupport/fuzz_seed.cpp)
target_include_directories(cubetrace_testsupport PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(cubetrace_testsupport PUBLIC cubetrace GTest::gtest cubetrace_warnings)

add_executable(cubetrace_tests ${CPU_TESTS})
target_link_libraries(cubetrace_tests PRIVATE cubetrace_testsupport cubetrace_cli_args cubetrace_viewer_core GTest::gtest_main
  nlohmann_json::nlohmann_json)
# Inputs that once crashed a fuzzer or a tool, each run by robustness_test.cpp.
target_compile_definitions(cubetrace_tests PRIVATE CUBETRACE_REGRESS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data/regress")
# Timeouts: a hung test fails in minutes instead of holding CI to its 90-minute limit (the
# slowest test, the GL soak, takes about 2 minutes on CI's 2 cores). scripts/test.sh reruns a
# test once when it timed out, and only then: Mesa 22.3's llvmpipe on Debian 12 has been seen
# to deadlock in its own threads (every thread in a futex wait inside swrast_dri.so, no CPU
# used), once in many runs of the suite. A test that fails is not rerun.
gtest_discover_tests(cubetrace_tests PROPERTIES LABELS cpu TIMEOUT 300 DISCOVERY_TIMEOUT 60)

add_executable(cubetrace_gltests ${GL_TESTS})
target_link_libraries(cubetrace_gltests PRIVATE cubetrace_testsupport cubetrace_viewer_core GTest::gtest_main
  nlohmann_json::nlohmann_json)
target_compile_definitions(cubetrace_gltests PRIVATE
  CUBETRACE_CLI_PATH="$<TARGET_FILE:cubetrace_cli>")
add_dependencies(cubetrace_gltests cubetrace_cli)
gtest_discover_tests(cubetrace_gltests PROPERTIES LABELS gl TIMEOUT 600 DISCOVERY_TIMEOUT 60)

# `cubetrace bench --quick` and friends, through the tool (CI runs them with everything else;
# `ctest -L bench` runs just these).
add_executable(cubetrace_benchtests bench_gltest.cpp)
target_link_libraries(cubetrace_benchtests PRIVATE cubetrace_testsupport GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cubetrace_benchtests PRIVATE CUBETRACE_CLI_PATH="$<TARGET_FILE:cubetrace_cli>")
add_dependencies(cubetrace_benchtests cubetrace_cli)
gtest_discover_tests(cubetrace_benchtests PROPERTIES TIMEOUT 300 DISCOVERY_TIMEOUT 60)
# CMake 3.25's gtest_discover_tests flattens list-valued properties (LABELS "gl;bench" would
# become LABELS gl, bench = ?), so the labels are set by a script ctest runs after it has read
# the discovered tests (TEST_INCLUDE_FILES run in the order they were added).
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/bench_labels.cmake
  "foreach(t IN LISTS cubetrace_benchtests_TESTS)\n  set_tests_properties(\${t} PROPERTIES LABELS \"gl;bench\")\nendforeach()\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/bench_labels.cmake)

# The windowed context needs an X server: run under xvfb-run (Debian package xvfb).
if(CUBETRACE_BUILD_VIEWER)
  add_executable(cubetrace_windowtest ${PROJECT_SOURCE_DIR}/apps/viewer/window_test_main.cpp)
  target_link_libraries(cubetrace_windowtest PRIVATE cubetrace_window cubetrace_warnings)
  find_program(XVFB_RUN xvfb-run)
  if(XVFB_RUN)
    add_test(NAME window.GlfwContextMatchesHeadless COMMAND ${XVFB_RUN} -a $<TARGET_FILE:cubetrace_windowtest>)
  else()
    add_test(NAME window.GlfwContextMatchesHeadless COMMAND $<TARGET_FILE:cubetrace_windowtest>)
  endif()
  set_tests_properties(window.GlfwContextMatchesHeadless PROPERTIES LABELS "gl;window" TIMEOUT 300)

  # cubetrace-view in scripted mode against `cubetrace render` of the same views.
  add_executable(cubetrace_viewertests viewer_windowtest.cpp)
  target_link_libraries(cubetrace_viewertests PRIVATE cubetrace_testsupport GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(cubetrace_viewertests PRIVATE CUBETRACE_CLI_PATH="$<TARGET_FILE:cubetrace_cli>"
    CUBETRACE_VIEW_PATH="$<TARGET_FILE:cubetrace_view>" CUBETRACE_VIEWER_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data/viewer")
  add_dependencies(cubetrace_viewertests cubetrace_cli cubetrace_view)
  if(XVFB_RUN)
    add_test(NAME window.ViewerMatchesRender COMMAND ${XVFB_RUN} -a $<TARGET_FILE:cubetrace_viewertests>)
  else()
    add_test(NAME window.ViewerMatchesRender COMMAND $<TARGET_FILE:cubetrace_viewertests>)
  endif()
  set_tests_properties(window.ViewerMatchesRender PROPERTIES LABELS "gl;window" TIMEOUT 600)
endif()

# The installed package as a user's project sees it: cmake --install into a temporary prefix,
# find_package(cubetrace 0.2) and pkg-config from a project of its own (tests/install/consumer),
# one frame rendered through it, examples/embed built against it and its mirror pixels checked
# against `cubetrace render`, and `cpack -G DEB` (scripts/check-install.sh). Not in the
# sanitizer build: its instrumented library needs the sanitizer runtime on the user's link line.
if(NOT CUBETRACE_SANITIZE)
  add_test(NAME install.PackageWorksFromAPrefix COMMAND ${PROJECT_SOURCE_DIR}/scripts/check-install.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(install.PackageWorksFromAPrefix PROPERTIES LABELS "gl;install" TIMEOUT 600)
endif()
