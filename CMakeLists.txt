cmake_minimum_required(VERSION 3.25)
project(cubetrace VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CUBETRACE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CUBETRACE_BUILD_VIEWER "Build the GLFW windowed context (and later the viewer)" ON)
option(CUBETRACE_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(CUBETRACE_SANITIZE "Build everything, tests included, with ASan + UBSan (preset asan, scripts/sanitize.sh)" OFF)
option(CUBETRACE_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang; preset fuzz, scripts/fuzz.sh)" OFF)

if(CUBETRACE_SANITIZE)
  # Before any target, so the library, the tools and the tests all get it. No recovery: undefined
  # behaviour aborts the test that hit it, and ctest reports the failure.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)

# ---- dependencies: Debian 12 packages only (scripts/install-deps.sh) ----------------------
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glm REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)

# ---- warnings ------------------------------------------------------------------------------
add_library(cubetrace_warnings INTERFACE)
target_compile_options(cubetrace_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${CUBETRACE_WERROR}>:-Werror>)

# ---- shaders, embedded into the binary at build time -----------------------------------------
file(GLOB_RECURSE CUBETRACE_SHADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*.glsl)
set(CUBETRACE_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${CUBETRACE_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/shaders
          -DOUTPUT=${CUBETRACE_EMBEDDED_SHADERS} -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  DEPENDS ${CUBETRACE_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedShaders.cmake
  COMMENT "Embedding GLSL shaders"
  VERBATIM)

# ---- the library ----------------------------------------------------------------------------
file(GLOB_RECURSE CUBETRACE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cubetrace STATIC ${CUBETRACE_SOURCES} ${CUBETRACE_EMBEDDED_SHADERS})
add_library(cubetrace::cubetrace ALIAS cubetrace)
target_include_directories(cubetrace
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(cubetrace PUBLIC CUBETRACE_VERSION="${PROJECT_VERSION}")
# A static library: its private dependencies reach the installed package as link-only
# dependencies, which cmake/cubetraceConfig.cmake.in finds again (find_dependency).
target_link_libraries(cubetrace
  PUBLIC glm::glm
  PRIVATE $<BUILD_INTERFACE:cubetrace_warnings> PkgConfig::EPOXY PkgConfig::STB OpenGL::EGL
          TinyGLTF::TinyGLTF tinyobjloader::tinyobjloader embree Threads::Threads)

# ---- programs -------------------------------------------------------------------------------
# Argument parsing is its own library so the tests (and fuzzers) can reach it.
add_library(cubetrace_cli_args STATIC apps/cli/args.cpp apps/cli/tool_args.cpp)
target_include_directories(cubetrace_cli_args PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps/cli)
target_link_libraries(cubetrace_cli_args PUBLIC cubetrace CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE cubetrace_warnings)

add_executable(cubetrace_cli apps/cli/main.cpp apps/cli/bench.cpp apps/cli/bench_plots.cpp apps/cli/bench_report.cpp
                             apps/cli/glare.cpp apps/cli/glare_report.cpp apps/cli/progress.cpp apps/cli/real_scenes.cpp)
set_target_properties(cubetrace_cli PROPERTIES OUTPUT_NAME cubetrace)
# stb: stb_easy_font for glare.png's legend.
target_link_libraries(cubetrace_cli PRIVATE cubetrace cubetrace_cli_args cubetrace_warnings CLI11::CLI11
  nlohmann_json::nlohmann_json PkgConfig::STB)

# The viewer's window-free part (scripts, camera, the state a frame is made from) is a library of
# its own, so the CPU tests reach it without a display.
add_library(cubetrace_viewer_core STATIC apps/viewer/script.cpp apps/viewer/camera_control.cpp apps/viewer/viewer.cpp)
target_include_directories(cubetrace_viewer_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps/viewer
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cubetrace_viewer_core PUBLIC cubetrace cubetrace_cli_args PRIVATE cubetrace_warnings)

if(CUBETRACE_BUILD_VIEWER)
  find_package(glfw3 3.3 REQUIRED)
  add_library(cubetrace_window STATIC apps/viewer/glfw_window.cpp)
  target_include_directories(cubetrace_window PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps/viewer
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(cubetrace_window PUBLIC cubetrace PRIVATE glfw PkgConfig::EPOXY cubetrace_warnings)

  # Dear ImGui: Debian's static libimgui.a carries the GLFW and OpenGL 3 backends.
  pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
  add_executable(cubetrace_view apps/viewer/main.cpp apps/viewer/panel.cpp)
  set_target_properties(cubetrace_view PROPERTIES OUTPUT_NAME cubetrace-view)
  target_include_directories(cubetrace_view PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(cubetrace_view PRIVATE cubetrace_viewer_core cubetrace_window PkgConfig::IMGUI glfw
    PkgConfig::EPOXY ${CMAKE_DL_LIBS} cubetrace_warnings)
endif()

# ---- install: the library, its public headers, the tools, a CMake package and a pkg-config
# file (docs/install.md) ------------------------------------------------------------------------
install(TARGETS cubetrace EXPORT cubetraceTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/cubetrace DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS cubetrace_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(CUBETRACE_BUILD_VIEWER)
  install(TARGETS cubetrace_view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

set(CUBETRACE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/cubetrace)
install(EXPORT cubetraceTargets NAMESPACE cubetrace:: DESTINATION ${CUBETRACE_CMAKE_DIR})
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/cubetraceConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/cubetraceConfig.cmake
  INSTALL_DESTINATION ${CUBETRACE_CMAKE_DIR})
# 0.x: a minor version may change the API, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cubetraceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cubetraceConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/cubetraceConfigVersion.cmake
  DESTINATION ${CUBETRACE_CMAKE_DIR})

# The prefix relative to the .pc file, so the package works wherever `cmake --install --prefix` puts it.
file(RELATIVE_PATH CUBETRACE_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(cmake/cubetrace.pc.in ${CMAKE_CURRENT_BINARY_DIR}/cubetrace.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cubetrace.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# `cpack -G DEB` in the build directory: a Debian package of all of the above.
set(CPACK_PACKAGE_NAME cubetrace)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "cubetrace")
set(CPACK_PACKAGE_CONTACT "cubetrace maintainers <cubetrace@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Accurate curved-mirror reflections by cubemap tracing (OpenGL 4.5): library, headers and tools")
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
# The tools' shared libraries come from dpkg-shlibdeps; the development packages are what the
# CMake package's find_dependency calls and the static library's link line need.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Where there is no GPU driver: Mesa's EGL and its software rasterizer (llvmpipe).
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libegl-mesa0, libgl1-mesa-dri")
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libglm-dev, libepoxy-dev, libegl-dev, libstb-dev, libtinygltf-dev, libtinyobjloader-dev, libembree-dev, libtbb-dev, pkg-config")
include(CPack)

# ---- tests ----------------------------------------------------------------------------------
if(CUBETRACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(CUBETRACE_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
