cmake_minimum_required(VERSION 3.20)
project(Opal VERSION 0.2.0 DESCRIPTION "Rendering middleware for light-transport effects" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_C_STANDARD 99)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(OPAL_BUILD_TESTS "Build tests and the conformance runner" ON)
option(OPAL_BUILD_TOOLS "Build opal-cts and opal-demo" ON)
option(OPAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

include(GNUInstallDirs)

if(OPAL_SANITIZE)
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
endif()

find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
find_path(OPAL_VULKAN_INCLUDE_DIR vulkan/vulkan_core.h REQUIRED)
find_path(OPAL_GL_INCLUDE_DIR GL/glcorearb.h REQUIRED)

set(OPAL_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-missing-field-initializers)

# A library's sources compiled once (position-independent, hidden visibility) into an object
# library, from which the shared libraries and opal_internal are made.
function(opal_object_library name)
    add_library(${name} OBJECT ${ARGN})
    set_target_properties(${name} PROPERTIES
        POSITION_INDEPENDENT_CODE ON
        CXX_VISIBILITY_PRESET hidden
        VISIBILITY_INLINES_HIDDEN ON)
    target_include_directories(${name}
        PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${OPAL_VULKAN_INCLUDE_DIR}>
        PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR} ${OPAL_GL_INCLUDE_DIR})
    target_compile_definitions(${name} PRIVATE OPAL_BUILDING_LIBRARY)
    target_compile_options(${name} PRIVATE ${OPAL_WARNINGS})
endfunction()

# A shared library of Opal's: versioned, exporting only what its version script lists, with no
# undefined symbols. Extra link options follow the script.
function(opal_shared_library name export_name version_script)
    target_include_directories(${name} PUBLIC
        $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    set_target_properties(${name} PROPERTIES
        VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
        EXPORT_NAME ${export_name}
        LINK_DEPENDS ${version_script})
    target_link_options(${name} PRIVATE "-Wl,--version-script=${version_script}" "-Wl,--exclude-libs,ALL"
                        "-Wl,--no-undefined" ${ARGN})
endfunction()

# The runtime (opal_objects: libopal), the bakers (opal_bake_objects: libopal_bake) and the CPU
# reference renderers (opal_reference_objects: libopal_reference), each compiled once;
# opal_internal (static, for the tools and tests that reach the internals) holds the first two.
opal_object_library(opal_objects)
find_package(Threads REQUIRED)
target_link_libraries(opal_objects PUBLIC Threads::Threads ${CMAKE_DL_LIBS})
find_package(embree 3 REQUIRED)
opal_object_library(opal_bake_objects)
target_link_libraries(opal_bake_objects PUBLIC Threads::Threads PRIVATE embree)
opal_object_library(opal_reference_objects)
# Draco (libdraco-dev on Debian 12: the shared draco::draco target) compresses .opalprt assets.
find_package(draco REQUIRED CONFIG)
if(NOT TARGET draco::draco)
    message(FATAL_ERROR "the draco CMake package does not define draco::draco (install libdraco-dev)")
endif()
target_link_libraries(opal_objects PRIVATE draco::draco)

add_subdirectory(src)
add_subdirectory(backends)

add_library(opal SHARED $<TARGET_OBJECTS:opal_objects>)
add_library(Opal::opal ALIAS opal)
target_link_libraries(opal PRIVATE Threads::Threads ${CMAKE_DL_LIBS} draco::draco)
opal_shared_library(opal opal ${PROJECT_SOURCE_DIR}/cmake/opal.map)

# libopal_bake: the bakers (Embree) over their own copy of the core and SH toolkit, whose
# errors land in libopal's per-thread last error; it exports only the bake functions.
opal_object_library(opal_bake_core ${OPAL_BAKE_CORE_SOURCES})
target_compile_definitions(opal_bake_core PRIVATE OPAL_FORWARD_ERRORS)
add_library(opal_bake SHARED $<TARGET_OBJECTS:opal_bake_objects> $<TARGET_OBJECTS:opal_bake_core>)
add_library(Opal::bake ALIAS opal_bake)
target_link_libraries(opal_bake PUBLIC opal PRIVATE embree Threads::Threads)
# -z nodelete: Embree's task threads (TBB) outlive a bake; a host that dlcloses libopal_bake
# (Mono does at exit) must not unmap the code they run.
opal_shared_library(opal_bake bake ${PROJECT_SOURCE_DIR}/cmake/opal_bake.map "-Wl,-z,nodelete")

# libopal_reference: the CPU reference renderers (opal_particles_reference.h), test oracles that
# Opal's tests and opal-cts link and a shipped game does not, over their own copy of the core
# and the optical model, whose errors land in libopal's per-thread last error as the bakers' do;
# it exports only the reference functions.
opal_object_library(opal_reference_core ${OPAL_REFERENCE_CORE_SOURCES})
target_compile_definitions(opal_reference_core PRIVATE OPAL_FORWARD_ERRORS)
add_library(opal_reference SHARED $<TARGET_OBJECTS:opal_reference_objects> $<TARGET_OBJECTS:opal_reference_core>)
add_library(Opal::reference ALIAS opal_reference)
target_link_libraries(opal_reference PUBLIC opal PRIVATE Threads::Threads)
opal_shared_library(opal_reference reference ${PROJECT_SOURCE_DIR}/cmake/opal_reference.map)

# Everything (runtime and bakers) in one static library for the tools and tests that reach the
# internals.
add_library(opal_internal STATIC $<TARGET_OBJECTS:opal_objects> $<TARGET_OBJECTS:opal_bake_objects>)
target_link_libraries(opal_internal PUBLIC opal_objects opal_bake_objects embree)
target_include_directories(opal_internal PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
# libopal_reference for the binaries that link opal_internal: the shared library alone on their
# link line, without libopal, so that their calls into the runtime keep resolving to their own
# static copy. libopal_reference still loads libopal (its NEEDED) at run time, unused; its
# errors reach the binary's own last error, because the binary defines
# opal_internal_set_last_error (opal_internal's core) and the linker exports it for the library
# that references it.
add_library(opal_reference_for_internal INTERFACE)
target_link_libraries(opal_reference_for_internal INTERFACE $<TARGET_LINKER_FILE:opal_reference>)
add_dependencies(opal_reference_for_internal opal_reference)

include(cmake/OpalInstall.cmake)

if(OPAL_BUILD_TOOLS OR OPAL_BUILD_TESTS)
    add_subdirectory(tools)
endif()
if(OPAL_BUILD_TESTS)
    enable_testing()
    add_subdirectory(examples)
    add_subdirectory(tests)
    add_subdirectory(bindings/csharp)
endif()
