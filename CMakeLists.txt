cmake_minimum_required(VERSION 3.18...3.31)
project(cpu_renderer LANGUAGES CXX)

if(NOT SKBUILD)
  message(WARNING "This CMake file is meant to be run by pip (scikit-build-core):\n"
                  "  scripts/setup.sh            # once: system packages, .venv and the editable build\n"
                  "  .venv/bin/pip install --no-build-isolation -e .   # rebuild after a C++ change")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CPU_RENDERER_WERROR "Treat compiler warnings as errors" OFF)
option(CPU_RENDERER_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

find_package(Python 3.10 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# The core: plain C++, no Python headers, one static library.
add_library(cpu_renderer_core STATIC
  cpu_renderer/core/clip.cpp
  cpu_renderer/core/color.cpp
  cpu_renderer/core/fragment.cpp
  cpu_renderer/core/fragment_program.cpp
  cpu_renderer/core/image.cpp
  cpu_renderer/core/image_drawable.cpp
  cpu_renderer/core/interpolate.cpp
  cpu_renderer/core/mesh.cpp
  cpu_renderer/core/output_merge.cpp
  cpu_renderer/core/raster_halfspace.cpp
  cpu_renderer/core/raster_lab.cpp
  cpu_renderer/core/render_engine.cpp
  cpu_renderer/core/render_state.cpp
  cpu_renderer/core/span_fill.cpp
  cpu_renderer/core/texture.cpp
  cpu_renderer/core/vertex.cpp)
target_include_directories(cpu_renderer_core PUBLIC cpu_renderer)
find_package(Threads REQUIRED)
target_link_libraries(cpu_renderer_core PUBLIC Threads::Threads)
target_compile_options(cpu_renderer_core PRIVATE -Wall -Wextra -Wpedantic)
# The core's functions call each other directly and may be inlined (no interposition of a symbol of the module:
# nothing outside it calls them), across its files too (link-time optimisation) outside the sanitizer build.
target_compile_options(cpu_renderer_core PRIVATE -fno-semantic-interposition)
include(CheckIPOSupported)
check_ipo_supported(RESULT CPU_RENDERER_LTO OUTPUT CPU_RENDERER_LTO_ERROR LANGUAGES CXX)
if(CPU_RENDERER_LTO AND NOT CPU_RENDERER_SANITIZE)
  set_target_properties(cpu_renderer_core PROPERTIES INTERPROCEDURAL_OPTIMIZATION ON)
endif()
if(CPU_RENDERER_WERROR)
  target_compile_options(cpu_renderer_core PRIVATE -Werror)
endif()
if(CPU_RENDERER_SANITIZE)
  target_compile_options(cpu_renderer_core PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(cpu_renderer_core PUBLIC -fsanitize=address,undefined)
endif()

# The binding layer: the module, and one file per room of the core.
nanobind_add_module(_core NB_STATIC NOMINSIZE
  cpu_renderer/_core.cpp
  cpu_renderer/bindings/drawable.cpp
  cpu_renderer/bindings/engine.cpp
  cpu_renderer/bindings/fragment.cpp
  cpu_renderer/bindings/image.cpp
  cpu_renderer/bindings/mesh.cpp
  cpu_renderer/bindings/raster.cpp
  cpu_renderer/bindings/state.cpp
  cpu_renderer/bindings/vertex.cpp)
target_link_libraries(_core PRIVATE cpu_renderer_core)
if(CPU_RENDERER_LTO AND NOT CPU_RENDERER_SANITIZE)
  set_target_properties(_core PROPERTIES INTERPROCEDURAL_OPTIMIZATION ON)
endif()
target_compile_options(_core PRIVATE -Wall -Wextra)
if(CPU_RENDERER_WERROR)
  target_compile_options(_core PRIVATE -Werror)
endif()
install(TARGETS _core LIBRARY DESTINATION cpu_renderer)

# The geometric oracle's per-sample passes (reports/kernel): the judge's own code, sharing nothing with the core
# above. Contraction off, so that every float64 operation rounds as numpy's does (the same bits as the Python
# definitions).
add_library(oracle_kernel STATIC reports/kernel/oracle_kernel.cpp)
target_compile_options(oracle_kernel PRIVATE -Wall -Wextra -Wpedantic -ffp-contract=off)
nanobind_add_module(_oracle_kernel NB_STATIC reports/_oracle_kernel.cpp)
target_link_libraries(_oracle_kernel PRIVATE oracle_kernel)
target_compile_options(_oracle_kernel PRIVATE -Wall -Wextra -ffp-contract=off)
if(CPU_RENDERER_WERROR)
  target_compile_options(oracle_kernel PRIVATE -Werror)
  target_compile_options(_oracle_kernel PRIVATE -Werror)
endif()
if(CPU_RENDERER_SANITIZE)
  target_compile_options(oracle_kernel PUBLIC -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(oracle_kernel PUBLIC -fsanitize=address,undefined)
endif()
install(TARGETS _oracle_kernel LIBRARY DESTINATION reports)
