// The implementations of tinygltf and tinyobjloader, compiled into the fuzzers with coverage and
// sanitizers (the library links Debian's shared builds of the same versions instead).
// Third-party code: fuzz/CMakeLists.txt compiles this file with -w, as its warnings are not ours to fix.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>

#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
