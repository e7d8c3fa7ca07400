# examples/embed: a host program with its own renderer that takes its reflections from the
# installed cubetrace package (docs/embedding.md). Built on its own, against an install prefix:
#   cmake -S examples/embed -B build-embed -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-embed
cmake_minimum_required(VERSION 3.25)
project(cubetrace_embed LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(cubetrace 0.2 CONFIG REQUIRED)
find_package(glfw3 3.3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

add_executable(embed main.cpp)
target_link_libraries(embed PRIVATE cubetrace::cubetrace glfw PkgConfig::EPOXY)
