cmake_minimum_required(VERSION 3.22)
project(paprsek VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PAPRSEK_BUILD_VIEWER "Build the GLFW + ImGui viewer into the paprsek executable" ON)
option(PAPRSEK_BUILD_TESTS "Build the GoogleTest suites" ON)
option(PAPRSEK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
set(PAPRSEK_SANITIZE "" CACHE STRING
    "Sanitizers for every target: empty, 'address,undefined' or 'thread' (see CMakePresets.json)")
option(PAPRSEK_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; implies coverage \
instrumentation of every target)" OFF)

if(PAPRSEK_SANITIZE)
  # Abort at the first report of any check, so that a test with undefined behaviour fails.
  add_compile_options(-fsanitize=${PAPRSEK_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${PAPRSEK_SANITIZE})
  add_compile_definitions(PAPRSEK_SANITIZED=1)
endif()
if(PAPRSEK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PAPRSEK_FUZZ needs clang (configure with CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(embree 3.13 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(JPEG REQUIRED)
# Debian's libtinygltf-dev: tinygltf built as a shared library (its README.Debian).
find_package(TinyGLTF REQUIRED)
find_package(Imath REQUIRED)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET GLOBAL stb)

set(PAPRSEK_WARNINGS -Wall -Wextra -Wno-missing-field-initializers)
# GCC 12 reports a false -Wrestrict inside std::string concatenation at -O2+ (GCC bug 105329).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  list(APPEND PAPRSEK_WARNINGS -Wno-restrict)
endif()

add_subdirectory(renderer)
add_subdirectory(app)

# `cmake --install build --prefix P`: P/bin/paprsek and its assets under P/share/paprsek. Scenes
# name their environment maps relative to themselves (../envmaps/...), so the folders keep the
# source tree's layout and an installed tree works wherever it is moved.
include(GNUInstallDirs)
install(TARGETS paprsek RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY assets/scenes assets/envmaps assets/regions
        DESTINATION ${CMAKE_INSTALL_DATADIR}/paprsek)

# `cpack -G DEB --config build/CPackConfig.cmake`: the same tree under /usr as a Debian package,
# its dependencies read from the binary's shared libraries (dpkg-shlibdeps).
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME paprsek)
set(CPACK_PACKAGE_CONTACT "paprsek developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "interactive, progressive CPU path tracer for seeing and measuring convergence")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)

if(PAPRSEK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(PAPRSEK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
