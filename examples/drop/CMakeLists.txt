# Built out of tree against an installed impactdem:
#   cmake -S examples/drop -B build-drop -DCMAKE_PREFIX_PATH=PREFIX && cmake --build build-drop
cmake_minimum_required(VERSION 3.25)
project(drop LANGUAGES C)
find_package(impactdem 0.1 REQUIRED)
add_executable(drop drop.c)
# the engine alone: libm, OpenMP and inih, nothing of HDF5 or cairo
target_link_libraries(drop PRIVATE impactdem::engine)
