# libFuzzer targets: the glTF loader, the OBJ/MTL loader, the command line's numeric parsers and
# the viewer's script parser.
# Configured with -DCUBETRACE_BUILD_FUZZERS=ON and clang (CMakePresets.json, preset "fuzz"); run
# by scripts/fuzz.sh, which also says what to do with a crash.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CUBETRACE_BUILD_FUZZERS needs clang for libFuzzer "
                      "(cmake --preset fuzz, or -DCMAKE_CXX_COMPILER=clang++)")
endif()

# Coverage for libFuzzer, and ASan + UBSan so that a memory error or undefined behaviour is a
# crash the fuzzer reports and minimises, not silent corruption.
set(CUBETRACE_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
    -fno-omit-frame-pointer -g)

# What the fuzzed code runs, compiled here with the flags above instead of linked from the
# library: src/scene/ (it needs no GL), the CLI's parsers, the viewer's script parser (it needs
# only args.h and the public headers, no window), and the implementations of tinygltf and
# tinyobjloader (parsers_impl.cpp), so their parsing of hostile bytes is checked by ASan too.
# stb_image stays Debian's build (libstb).
file(GLOB CUBETRACE_FUZZ_SCENE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/scene/*.cpp)
add_library(cubetrace_fuzz_code STATIC ${CUBETRACE_FUZZ_SCENE_SOURCES} ${PROJECT_SOURCE_DIR}/apps/cli/args.cpp
  ${PROJECT_SOURCE_DIR}/apps/viewer/script.cpp parsers_impl.cpp)
# Their warnings are not ours to fix (-w). Both libraries cast hostile numbers to int without a
# range check (tinyobj: a `vw` joint id of 1e38, found by fuzz_obj; tinygltf: through its JSON
# library, an index of 1e300): undefined behaviour that x86-64 turns into INT_MIN and ARM64 into
# INT_MAX, both then refused by cubetrace's own range checks, or in fields it ignores. Debian's
# builds, which the tools link, behave the same, so that check is off for these two only.
set_source_files_properties(parsers_impl.cpp PROPERTIES COMPILE_OPTIONS "-w;-fno-sanitize=float-cast-overflow")
target_include_directories(cubetrace_fuzz_code PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/src
  ${PROJECT_SOURCE_DIR}/apps/cli ${PROJECT_SOURCE_DIR}/apps/viewer)
# tinyobjloader's package sets TINYOBJLOADER_USE_DOUBLE for its users; the implementation
# compiled here must agree with the header the loader sees.
get_target_property(CUBETRACE_TINYOBJ_DEFINITIONS tinyobjloader::tinyobjloader INTERFACE_COMPILE_DEFINITIONS)
if(CUBETRACE_TINYOBJ_DEFINITIONS)
  target_compile_definitions(cubetrace_fuzz_code PUBLIC ${CUBETRACE_TINYOBJ_DEFINITIONS})
endif()
target_compile_options(cubetrace_fuzz_code PUBLIC ${CUBETRACE_FUZZ_FLAGS})
target_link_options(cubetrace_fuzz_code PUBLIC -fsanitize=address,undefined)
target_link_libraries(cubetrace_fuzz_code PUBLIC glm::glm nlohmann_json::nlohmann_json PkgConfig::STB
  PRIVATE cubetrace_warnings)

foreach(target gltf obj cli_args script)
  add_executable(cubetrace_fuzz_${target} ${target}_fuzzer.cpp)
  set_target_properties(cubetrace_fuzz_${target} PROPERTIES OUTPUT_NAME fuzz_${target})
  target_link_options(cubetrace_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(cubetrace_fuzz_${target} PRIVATE cubetrace_fuzz_code cubetrace_warnings)
endforeach()
