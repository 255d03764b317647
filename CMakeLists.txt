cmake_minimum_required(VERSION 3.25)
project(baresa VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BARESA_BUILD_TESTS "Build the doctest suite" ON)
option(BARESA_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(BARESA_BUILD_PYTHON "Build the Python module (python/) when pybind11 and Python headers are found" ON)
# Reliability builds (each in its own build folder; scripts/setup.sh sanitize, scripts/fuzz.sh):
# BARESA_SANITIZE instruments everything with AddressSanitizer + UndefinedBehaviorSanitizer;
# BARESA_FUZZ (clang) also adds libFuzzer coverage and builds the fuzz/ targets.
option(BARESA_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(BARESA_FUZZ "Build the libFuzzer targets in fuzz/ (clang; implies BARESA_SANITIZE)" OFF)
if(BARESA_FUZZ)
  set(BARESA_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# Test time limits (seconds) scale with the build: an instrumented suite runs 3-5 times slower
# (the model tests took more than 1200 s under ASan + UBSan on 2 cores).
set(BARESA_TEST_TIMEOUT_SCALE 1)
if(BARESA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  set(BARESA_TEST_TIMEOUT_SCALE 5)
endif()
math(EXPR BARESA_TEST_TIMEOUT "1200 * ${BARESA_TEST_TIMEOUT_SCALE}")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(OpenCL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP)
find_package(ZLIB REQUIRED)
find_path(LBFGSPP_INCLUDE_DIR LBFGS.h PATH_SUFFIXES LBFGSpp/.. REQUIRED)

# ---------------------------------------------------------------------------
# Kernels: every kernels/*.cl is embedded into the library as a byte array, so an
# installed binary needs no source tree.
# kernels/*.clh (code shared by several programs) are pasted in where a program includes them.
file(GLOB BARESA_KERNEL_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.cl
     ${CMAKE_CURRENT_SOURCE_DIR}/kernels/*.clh)
set(BARESA_EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${BARESA_EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${BARESA_EMBEDDED_CPP}
          -DKERNEL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/kernels
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedKernels.cmake
  DEPENDS ${BARESA_KERNEL_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedKernels.cmake
  COMMENT "Embedding OpenCL kernels")

# The built-in schedules (src/match/builtin_schedules.json), embedded into the match component
# and read by the reader of schedule files.
set(BARESA_SCHEDULES_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_schedules.cpp)
add_custom_command(
  OUTPUT ${BARESA_SCHEDULES_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${BARESA_SCHEDULES_CPP}
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/src/match/builtin_schedules.json
          -DNAMESPACE=baresa::detail -DFUNCTION=builtin_schedules_json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedDocument.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/match/builtin_schedules.json
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedDocument.cmake
  COMMENT "Embedding the built-in schedules")

# ---------------------------------------------------------------------------
# The library is made of components (one static library each, src/<component>/), so a
# component can be built and tested on its own; baresa::baresa links them all.
# core: meshes, I/O, errors, progress; cl: OpenCL runtime (RAII handles, devices, program
# cache, embedded kernels); varifold: kernel varifold/current; h2: split H2 metric and path
# energy; render: software rasteriser; scan: simulated scans (re-meshing, noise, holes);
# synth: body models, skinning, motions; match: path optimiser and schedules; model: BaRe-ESA
# latent model (model folders, training) and its problems; eval: evaluation metrics; batch:
# jobs shared by processes in one folder (claims, shards, a fingerprint manifest).
set(BARESA_COMPONENTS core cl varifold h2 render scan synth match batch model eval)
set(BARESA_COMPONENT_DEPS_core "")
set(BARESA_COMPONENT_DEPS_cl core)
set(BARESA_COMPONENT_DEPS_varifold core cl)
set(BARESA_COMPONENT_DEPS_h2 core cl)
set(BARESA_COMPONENT_DEPS_render core)
set(BARESA_COMPONENT_DEPS_scan core)
set(BARESA_COMPONENT_DEPS_synth core scan)
set(BARESA_COMPONENT_DEPS_match core cl varifold h2 render)
set(BARESA_COMPONENT_DEPS_model core varifold h2 match synth scan render batch)
set(BARESA_COMPONENT_DEPS_eval core varifold scan h2 match synth render model)
set(BARESA_COMPONENT_DEPS_batch core)

set(BARESA_INSTALLED_TARGETS "")
foreach(comp IN LISTS BARESA_COMPONENTS)
  file(GLOB comp_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${comp}/*.cpp)
  if(comp STREQUAL "cl")
    list(APPEND comp_sources ${BARESA_EMBEDDED_CPP})
  elseif(comp STREQUAL "match")
    list(APPEND comp_sources ${BARESA_SCHEDULES_CPP})
  endif()
  if(NOT comp_sources)
    continue()
  endif()
  set(target baresa_${comp})
  add_library(${target} STATIC ${comp_sources})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${comp})
  add_library(baresa::${comp} ALIAS ${target})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
  target_link_libraries(${target} PUBLIC Eigen3::Eigen)
  # Only cl's headers include OpenCL's; the components above it (varifold, h2 and what uses
  # them) get it through their dependency on cl, the others never see it.
  if(comp STREQUAL "cl")
    target_compile_definitions(${target} PUBLIC CL_TARGET_OPENCL_VERSION=120)
    target_link_libraries(${target} PUBLIC OpenCL::OpenCL)
  endif()
  foreach(dep IN LISTS BARESA_COMPONENT_DEPS_${comp})
    if(TARGET baresa_${dep})
      target_link_libraries(${target} PUBLIC baresa_${dep})
    endif()
  endforeach()
  # PUBLIC: the reports are nlohmann::json values in the public headers (json_fwd.hpp there;
  # a caller that reads a report includes <nlohmann/json.hpp>).
  target_link_libraries(${target} PUBLIC nlohmann_json::nlohmann_json)
  if(OpenMP_CXX_FOUND)
    target_link_libraries(${target} PRIVATE OpenMP::OpenMP_CXX)
  endif()
  list(APPEND BARESA_INSTALLED_TARGETS ${target})
endforeach()
# PNG compression (render/png.cpp).
target_link_libraries(baresa_render PRIVATE ZLIB::ZLIB)
# Words in pictures (render/text_canvas.cpp): Cairo (Debian libcairo2-dev) draws the DejaVu
# Sans font (fonts-dejavu-core) found through fontconfig. Linked by full path, so the installed
# package needs no pkg-config module of its own.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED cairo)
target_include_directories(baresa_render PRIVATE ${CAIRO_INCLUDE_DIRS})
target_link_libraries(baresa_render PRIVATE ${CAIRO_LINK_LIBRARIES})
# HDF5 (C library, Debian libhdf5-dev) reads DFAUST-layout registration files for training;
# without it `baresa train --hdf5` says so.
enable_language(C)  # FindHDF5 test-compiles a C program
find_package(HDF5 COMPONENTS C)
if(HDF5_FOUND AND TARGET baresa_model)
  target_include_directories(baresa_model PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(baresa_model PRIVATE BARESA_HAVE_HDF5 ${HDF5_C_DEFINITIONS})
  target_link_libraries(baresa_model PRIVATE ${HDF5_C_LIBRARIES})
endif()
foreach(comp match model)
  if(TARGET baresa_${comp})
    target_include_directories(baresa_${comp} PRIVATE ${LBFGSPP_INCLUDE_DIR})
  endif()
endforeach()

if(TARGET baresa_eval)  # the evaluation report records the version
  target_compile_definitions(baresa_eval PRIVATE BARESA_VERSION="${PROJECT_VERSION}")
endif()

add_library(baresa INTERFACE)
set_target_properties(baresa PROPERTIES EXPORT_NAME baresa)
add_library(baresa::baresa ALIAS baresa)
target_link_libraries(baresa INTERFACE ${BARESA_INSTALLED_TARGETS})
list(APPEND BARESA_INSTALLED_TARGETS baresa)

# ---------------------------------------------------------------------------
# Command-line tool: one file per subcommand in src/cli/.
file(GLOB BARESA_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
# Each command's --help text is its section of docs/commands.md, embedded at build time
# (cli/command_help.cpp): the reference and the binary print one text.
set(BARESA_COMMANDS_DOC_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/commands_document.cpp)
add_custom_command(
  OUTPUT ${BARESA_COMMANDS_DOC_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${BARESA_COMMANDS_DOC_CPP}
          -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/docs/commands.md
          -DNAMESPACE=baresa::cli -DFUNCTION=commands_document
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedDocument.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/docs/commands.md ${CMAKE_CURRENT_SOURCE_DIR}/cmake/EmbedDocument.cmake
  COMMENT "Embedding docs/commands.md")
add_executable(baresa_cli ${BARESA_CLI_SOURCES} ${BARESA_COMMANDS_DOC_CPP})
set_target_properties(baresa_cli PROPERTIES OUTPUT_NAME baresa)
target_compile_options(baresa_cli PRIVATE -Wall -Wextra)
target_include_directories(baresa_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(baresa_cli PRIVATE baresa nlohmann_json::nlohmann_json)

# ---------------------------------------------------------------------------
install(TARGETS ${BARESA_INSTALLED_TARGETS} EXPORT baresaTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS baresa_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/baresa DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT baresaTargets NAMESPACE baresa::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baresa)
configure_package_config_file(cmake/baresaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/baresaConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baresa)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/baresaConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/baresaConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/baresaConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/baresa)

# ---------------------------------------------------------------------------
if(BARESA_BUILD_TESTS)
  enable_testing()
  find_package(doctest REQUIRED)
  # PoCL's kernel cache lives inside the build tree for tests (docs/performance.md "Kernel
  # compilation": cold builds cost 0.5-0.8 s per program, warm ones 0.03 s).
  set(BARESA_TEST_ENV
    "POCL_CACHE_DIR=${CMAKE_CURRENT_BINARY_DIR}/pocl-cache"
    "BARESA_TEST_ASSETS=${CMAKE_CURRENT_SOURCE_DIR}/tests/assets"
    "BARESA_SHARED_DIR=${CMAKE_CURRENT_SOURCE_DIR}/../shared"
    "BARESA_CLI=$<TARGET_FILE:baresa_cli>"
    "BARESA_BENCH_DIR=${CMAKE_CURRENT_BINARY_DIR}/bench")
  # tests/<component>/*.cpp form one executable test_<component>.
  foreach(comp IN LISTS BARESA_COMPONENTS)
    file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/${comp}/*.cpp)
    if(NOT test_sources OR NOT TARGET baresa_${comp})
      continue()
    endif()
    add_executable(test_${comp} ${CMAKE_CURRENT_SOURCE_DIR}/tests/doctest_main.cpp ${test_sources})
    target_include_directories(test_${comp} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests
      ${CMAKE_CURRENT_SOURCE_DIR}/src)
    # Tests may use any component (e.g. the built-in mannequin as test data for matching).
    target_link_libraries(test_${comp} PRIVATE baresa doctest::doctest
      nlohmann_json::nlohmann_json)
    if(OpenMP_CXX_FOUND)
      target_link_libraries(test_${comp} PRIVATE OpenMP::OpenMP_CXX)
    endif()
    if(comp STREQUAL "match" OR comp STREQUAL "model")
      target_include_directories(test_${comp} PRIVATE ${LBFGSPP_INCLUDE_DIR})
    endif()
    # The model tests write DFAUST-layout HDF5 files with the C library directly.
    if(comp STREQUAL "model" AND HDF5_FOUND)
      target_include_directories(test_${comp} PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
      target_compile_definitions(test_${comp} PRIVATE BARESA_HAVE_HDF5)
      target_link_libraries(test_${comp} PRIVATE ${HDF5_C_LIBRARIES})
    endif()
    add_dependencies(test_${comp} baresa_cli)
    add_test(NAME ${comp} COMMAND test_${comp})
    set_tests_properties(${comp} PROPERTIES ENVIRONMENT "${BARESA_TEST_ENV}" TIMEOUT ${BARESA_TEST_TIMEOUT})
  endforeach()
  # The fuzz targets replayed over their committed inputs in this build (deterministic, no
  # clang): fuzz/corpus/<target> (seeds and the corpus kept from fuzzing) and
  # fuzz/crashes/<target> (every crash found, fixed since). Random fuzzing is scripts/fuzz.sh.
  # Each target's LLVMFuzzerTestOneInput is renamed baresa_fuzz_<target> so that one
  # executable, fuzz_replay, holds them all.
  file(GLOB fuzz_target_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  set(fuzz_registry "")
  set(fuzz_objects "")
  foreach(src IN LISTS fuzz_target_sources)
    get_filename_component(name ${src} NAME_WE)
    string(APPEND fuzz_registry "BARESA_FUZZ_TARGET(${name})\n")
    add_library(replay_${name} OBJECT ${src})
    target_compile_definitions(replay_${name} PRIVATE LLVMFuzzerTestOneInput=baresa_fuzz_${name})
    target_include_directories(replay_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
      ${CMAKE_CURRENT_SOURCE_DIR}/fuzz ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_link_libraries(replay_${name} PRIVATE baresa nlohmann_json::nlohmann_json)
    list(APPEND fuzz_objects $<TARGET_OBJECTS:replay_${name}>)
  endforeach()
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/fuzz_registry.inc
       CONTENT "${fuzz_registry}")
  add_executable(fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp ${fuzz_objects})
  target_include_directories(fuzz_replay PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_link_libraries(fuzz_replay PRIVATE baresa nlohmann_json::nlohmann_json)
  if(OpenMP_CXX_FOUND)
    target_link_libraries(fuzz_replay PRIVATE OpenMP::OpenMP_CXX)
  endif()
  foreach(src IN LISTS fuzz_target_sources)
    get_filename_component(name ${src} NAME_WE)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/crashes/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/crashes/${name})
    endif()
    add_test(NAME fuzz_replay_${name} COMMAND fuzz_replay ${name} ${inputs})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz_replay TIMEOUT 600)
  endforeach()
  # find_package(baresa) from an installed tree, and the installed CLI without the sources.
  add_test(NAME install_consumer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/install_consumer.sh ${CMAKE_CURRENT_BINARY_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(install_consumer PROPERTIES ENVIRONMENT "${BARESA_TEST_ENV}" TIMEOUT 600)
  # No function under src/ above 80 lines without a comment saying why (scripts/long_functions.py).
  find_program(BARESA_CHECK_PYTHON3 NAMES python3)
  if(BARESA_CHECK_PYTHON3)
    add_test(NAME long_functions
      COMMAND ${BARESA_CHECK_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/scripts/long_functions.py
              ${CMAKE_CURRENT_SOURCE_DIR}/src)
    set_tests_properties(long_functions PROPERTIES TIMEOUT 120)
  endif()
endif()

if(BARESA_BUILD_PYTHON)
  add_subdirectory(python)
  if(TARGET baresa_python AND BARESA_BUILD_TESTS)
    # install_consumer also imports the installed module.
    set_property(TEST install_consumer APPEND PROPERTY ENVIRONMENT "BARESA_PYTHON=${Python_EXECUTABLE}")
  endif()
endif()

# fuzz/*.cpp: one libFuzzer executable each (build/fuzz_<name>); scripts/fuzz.sh runs them.
if(BARESA_FUZZ)
  file(GLOB fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_*.cpp)
  foreach(src IN LISTS fuzz_sources)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src
      ${CMAKE_CURRENT_SOURCE_DIR}/fuzz ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    # Only the components a target exercises (so that the fuzz build takes minutes): the
    # readers of the model component are compiled into their targets on their own.
    set(fuzz_lib baresa_core)
    set(fuzz_model_source "")
    if(name STREQUAL "fuzz_schedule")
      set(fuzz_lib baresa_match)
    elseif(name STREQUAL "fuzz_batch_files")
      set(fuzz_model_source batch_files.cpp)
    elseif(name STREQUAL "fuzz_code_npy")
      set(fuzz_model_source code_files.cpp)
    elseif(name MATCHES "^fuzz_model(_json)?$")
      set(fuzz_model_source latent_model.cpp)
      set(fuzz_lib baresa_match)
    elseif(name STREQUAL "fuzz_hdf5")
      set(fuzz_model_source training_data.cpp)
      set(fuzz_lib baresa_synth)
      if(HDF5_FOUND)
        target_include_directories(${name} PRIVATE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
        target_compile_definitions(${name} PRIVATE BARESA_HAVE_HDF5 ${HDF5_C_DEFINITIONS})
        target_link_libraries(${name} PRIVATE ${HDF5_C_LIBRARIES})
      endif()
    endif()
    if(fuzz_model_source)
      target_sources(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src/model/${fuzz_model_source})
    endif()
    target_link_libraries(${name} PRIVATE ${fuzz_lib} nlohmann_json::nlohmann_json)
    if(OpenMP_CXX_FOUND)
      target_link_libraries(${name} PRIVATE OpenMP::OpenMP_CXX)
    endif()
  endforeach()
endif()

if(BARESA_BUILD_BENCH)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(src IN LISTS bench_sources)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
    # No -march=native here: the library is built without it, and Eigen objects crossing
    # the boundary would then be allocated and freed with different alignment rules (crash).
    target_compile_options(${name} PRIVATE -O3)
    target_link_libraries(${name} PRIVATE baresa nlohmann_json::nlohmann_json)
    if(OpenMP_CXX_FOUND)
      target_link_libraries(${name} PRIVATE OpenMP::OpenMP_CXX)
    endif()
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/bench)
  endforeach()
endif()
