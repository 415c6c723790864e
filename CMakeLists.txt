cmake_minimum_required(VERSION 3.18)
project(mesolith VERSION 0.1.0 LANGUAGES CXX)

# Release with -O3 by default; OpenMP for the column loops.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
option(MESOLITH_TESTS "Build the C++ tests" ON)
# A separate build of the core and the C++ tests under AddressSanitizer and
# UndefinedBehaviorSanitizer (no Python module): ./dev test runs it in build-asan/.
option(MESOLITH_SANITIZE "Build the C++ tests with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(MESOLITH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# The Python module is built for, and imported by, Debian's /usr/bin/python3.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
find_package(OpenMP REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
set(_py "python${Python3_VERSION_MAJOR}${Python3_VERSION_MINOR}")
set(_np "numpy${Python3_VERSION_MAJOR}${Python3_VERSION_MINOR}")
find_package(Boost REQUIRED COMPONENTS ${_py} ${_np})
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML)

# Core and engines: one object library, linked whole into the module and the tests, so that
# every engine's one-line registration (a static object) is kept.
file(GLOB MESOLITH_CORE_SOURCES CONFIGURE_DEPENDS core/*.cpp)
file(GLOB_RECURSE MESOLITH_ENGINE_SOURCES CONFIGURE_DEPENDS engines/*.cpp)
add_library(mesolith_core OBJECT ${MESOLITH_CORE_SOURCES} ${MESOLITH_ENGINE_SOURCES})
target_include_directories(mesolith_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(mesolith_core PRIVATE -Wall -Wextra)
# No contraction of a * b + c into FMA anywhere: the vector kernels give the scalar code's bits
# only if both round every product (doc/performance.md, "SIMD kernels"). The baseline x86-64
# has no FMA, so this changes no bits of the plain sources.
add_compile_options(-ffp-contract=off)
target_compile_options(mesolith_core PRIVATE -ffp-contract=off)
# The per-ISA kernels (runtime dispatch, core/Simd.hpp): only these sources get the AVX flags, and
# they include no inline code of the project (engines/bond/BondKernelSimd.hpp says why). They throw
# and call nothing that throws: -fno-exceptions keeps the C++ personality's weak reference out of
# their objects (tests/cpp/check_simd_objects.sh accepts no weak symbol there).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  file(GLOB MESOLITH_AVX2_SOURCES CONFIGURE_DEPENDS engines/*/*Avx2.cpp)
  file(GLOB MESOLITH_AVX512_SOURCES CONFIGURE_DEPENDS engines/*/*Avx512.cpp)
  set_source_files_properties(${MESOLITH_AVX2_SOURCES} PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off;-fno-exceptions")
  set_source_files_properties(${MESOLITH_AVX512_SOURCES} PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-ffp-contract=off;-fno-exceptions")
else()
  target_compile_definitions(mesolith_core PRIVATE MESOLITH_NO_SIMD)
endif()
target_link_libraries(mesolith_core PUBLIC OpenMP::OpenMP_CXX Eigen3::Eigen ${VTK_LIBRARIES})

# The Boost.Python module, placed in <build>/python/mesolith/ (the package py/mesolith adds
# that folder to its search path). Not in a sanitizer build (the interpreter is not instrumented).
if(NOT MESOLITH_SANITIZE)
  Python3_add_library(_mesolith MODULE py/module.cpp $<TARGET_OBJECTS:mesolith_core>)
  target_include_directories(_mesolith PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(_mesolith PRIVATE mesolith_core Boost::${_py} Boost::${_np} Python3::NumPy)
  set_target_properties(_mesolith PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/mesolith)
  vtk_module_autoinit(TARGETS _mesolith MODULES ${VTK_LIBRARIES})
endif()

if(MESOLITH_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  # The per-ISA objects define only their entry points: no weak (inline, template) definition
  # that the linker could pick for the whole program (engines/bond/BondKernelSimd.hpp).
  if(MESOLITH_AVX2_SOURCES OR MESOLITH_AVX512_SOURCES)
    add_test(NAME SimdObjects.DefineOnlyTheirEntryPoints
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/check_simd_objects.sh "$<TARGET_OBJECTS:mesolith_core>"
      COMMAND_EXPAND_LISTS)
  endif()
endif()

# The libFuzzer target of the checkpoint loader (clang only; tests/fuzz/run.sh).
option(MESOLITH_FUZZ "Build the checkpoint fuzzer (needs clang)" OFF)
if(MESOLITH_FUZZ)
  # Without the CRC-32 check (a mutated member would never get past it), so that the fuzzer
  # reaches the .npy parser and the restore's validation. Only in this build folder.
  target_compile_definitions(mesolith_core PUBLIC MESOLITH_FUZZING_BUILD)
  target_compile_options(mesolith_core PRIVATE -fsanitize=fuzzer-no-link)  # coverage of the core
  add_executable(fuzz_checkpoint tests/fuzz/fuzz_checkpoint.cpp $<TARGET_OBJECTS:mesolith_core>)
  target_compile_options(fuzz_checkpoint PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_checkpoint PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_checkpoint PRIVATE mesolith_core)
  add_executable(seed_corpus tests/fuzz/seed_corpus.cpp $<TARGET_OBJECTS:mesolith_core>)
  target_link_libraries(seed_corpus PRIVATE mesolith_core)
  vtk_module_autoinit(TARGETS fuzz_checkpoint seed_corpus MODULES ${VTK_LIBRARIES})
endif()
