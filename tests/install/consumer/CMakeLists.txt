# A program outside this source tree that uses the installed package the way a user's project
# would (scripts/check-install.sh builds it against a temporary prefix).
cmake_minimum_required(VERSION 3.25)
project(cubetrace_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(cubetrace 0.2 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE cubetrace::cubetrace)
