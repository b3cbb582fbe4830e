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

# Every library source is compiled once into opal_objects; libopal (shared, exports opal_*
# only) and opal_internal (static, for the conformance runner and unit tests that reach the
# RHI) are both made from it.
add_library(opal_objects OBJECT)
set_target_properties(opal_objects PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(opal_objects
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${OPAL_VULKAN_INCLUDE_DIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR} ${OPAL_GL_INCLUDE_DIR})
target_compile_definitions(opal_objects PRIVATE OPAL_BUILDING_LIBRARY)
target_compile_options(opal_objects PRIVATE ${OPAL_WARNINGS})
find_package(Threads REQUIRED)
target_link_libraries(opal_objects PUBLIC Threads::Threads ${CMAKE_DL_LIBS})
find_package(embree 3 REQUIRED)
# The bakers, compiled once like the runtime: into libopal_bake and into opal_internal.
add_library(opal_bake_objects OBJECT)
set_target_properties(opal_bake_objects PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(opal_bake_objects
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${OPAL_VULKAN_INCLUDE_DIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
target_compile_definitions(opal_bake_objects PRIVATE OPAL_BUILDING_LIBRARY)
target_compile_options(opal_bake_objects PRIVATE ${OPAL_WARNINGS})
target_link_libraries(opal_bake_objects PUBLIC Threads::Threads PRIVATE embree)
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
target_link_libraries(opal PRIVATE Threads::Threads ${CMAKE_DL_LIBS})
target_link_libraries(opal PRIVATE draco::draco)
target_include_directories(opal PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(opal PROPERTIES
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    EXPORT_NAME opal
    LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/opal.map)
target_link_options(opal PRIVATE "-Wl,--version-script=${PROJECT_SOURCE_DIR}/cmake/opal.map" "-Wl,--exclude-libs,ALL" "-Wl,--no-undefined")

# libopal_bake: the bakers (Embree) over their own copy of the core and SH toolkit, whose
# errors land in libopal's per-thread last error; it exports only the bake functions.
add_library(opal_bake_core OBJECT ${OPAL_BAKE_CORE_SOURCES})
set_target_properties(opal_bake_core PROPERTIES
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(opal_bake_core PRIVATE ${PROJECT_SOURCE_DIR}/include ${OPAL_VULKAN_INCLUDE_DIR}
                           ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})
target_compile_definitions(opal_bake_core PRIVATE OPAL_BUILDING_LIBRARY OPAL_FORWARD_ERRORS)
target_compile_options(opal_bake_core PRIVATE ${OPAL_WARNINGS})
add_library(opal_bake SHARED $<TARGET_OBJECTS:opal_bake_objects> $<TARGET_OBJECTS:opal_bake_core>)
add_library(Opal::bake ALIAS opal_bake)
target_link_libraries(opal_bake PUBLIC opal PRIVATE embree Threads::Threads)
target_include_directories(opal_bake PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(opal_bake PROPERTIES
    VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
    EXPORT_NAME bake
    LINK_DEPENDS ${PROJECT_SOURCE_DIR}/cmake/opal_bake.map)
# -z nodelete: Embree's task threads (TBB) outlive a bake; a host that dlcloses libopal_bake
# (Mono does at exit) must not unmap the code they run.
target_link_options(opal_bake PRIVATE "-Wl,--version-script=${PROJECT_SOURCE_DIR}/cmake/opal_bake.map"
                    "-Wl,--exclude-libs,ALL" "-Wl,--no-undefined" "-Wl,-z,nodelete")

# Everything (runtime and bakers) in one static library for the tools and tests that reach the
# internals.
add_library(opal_internal STATIC $<TARGET_OBJECTS:opal_objects> $<TARGET_OBJECTS:opal_bake_objects>)
target_link_libraries(opal_internal PUBLIC opal_objects opal_bake_objects embree)
target_include_directories(opal_internal PUBLIC ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR})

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
