# C# binding: the generated P/Invoke layer (Opal.Native.g.cs, from the headers by generate.py),
# the wrapper (Opal.cs), and their tests under Mono:
#   csharp_binding_up_to_date  the committed generated files match the headers (drift check)
#   csharp_binding_tests       the binding against the built libopal (tests/BindingTests.cs)
#   csharp_layout_matches_c    sizeof/offsetof of every public struct and field, C vs Marshal
# Regenerate after a header change: cmake --build <build> --target csharp_generate

option(OPAL_BUILD_CSHARP "Build and test the C# binding (needs Mono: mcs and mono)" ON)
if(NOT OPAL_BUILD_CSHARP)
    return()
endif()

find_program(OPAL_MCS mcs)
find_program(OPAL_MONO mono)
if(NOT OPAL_MCS OR NOT OPAL_MONO)
    message(FATAL_ERROR "The C# binding needs Mono's mcs and mono (Debian: mono-mcs, mono-runtime); "
                        "configure with -DOPAL_BUILD_CSHARP=OFF to build without it.")
endif()

# generate.py needs an interpreter with clang.cindex (Debian: python3-clang), which a
# virtualenv or pyenv interpreter found as Python3_EXECUTABLE may not have.
if(NOT OPAL_CINDEX_PYTHON)
    foreach(candidate IN ITEMS "${Python3_EXECUTABLE}" /usr/bin/python3)
        if(candidate AND EXISTS "${candidate}")
            execute_process(COMMAND "${candidate}" -c "import clang.cindex; clang.cindex.Index.create()"
                            RESULT_VARIABLE cindex_status OUTPUT_QUIET ERROR_QUIET)
            if(cindex_status EQUAL 0)
                set(OPAL_CINDEX_PYTHON "${candidate}" CACHE FILEPATH "Python interpreter with clang.cindex")
                break()
            endif()
        endif()
    endforeach()
endif()

set(OPAL_CS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(OPAL_CS_OUT ${CMAKE_CURRENT_BINARY_DIR})
# Every wrapper file in this folder (Opal.cs and one Opal<Module>.cs per module) and every
# <Module>Tests.cs under tests/: a new module adds its files without touching this list.
file(GLOB OPAL_CS_SOURCES CONFIGURE_DEPENDS ${OPAL_CS_DIR}/*.cs)
file(GLOB OPAL_CS_TEST_SOURCES CONFIGURE_DEPENDS ${OPAL_CS_DIR}/tests/*Tests.cs)
list(SORT OPAL_CS_SOURCES)
list(SORT OPAL_CS_TEST_SOURCES)
set(OPAL_MCS_FLAGS -unsafe -warnaserror+ -debug -optimize+ -langversion:7)

add_custom_command(
    OUTPUT ${OPAL_CS_OUT}/Opal.dll
    COMMAND ${OPAL_MCS} ${OPAL_MCS_FLAGS} -target:library -out:${OPAL_CS_OUT}/Opal.dll ${OPAL_CS_SOURCES}
    DEPENDS ${OPAL_CS_SOURCES}
    COMMENT "Compiling the C# binding Opal.dll"
    VERBATIM)
add_custom_command(
    OUTPUT ${OPAL_CS_OUT}/OpalBindingTests.exe
    COMMAND ${OPAL_MCS} ${OPAL_MCS_FLAGS} -target:exe -r:${OPAL_CS_OUT}/Opal.dll
            -out:${OPAL_CS_OUT}/OpalBindingTests.exe
            ${OPAL_CS_DIR}/tests/Harness.cs ${OPAL_CS_TEST_SOURCES}
    DEPENDS ${OPAL_CS_OUT}/Opal.dll ${OPAL_CS_DIR}/tests/Harness.cs ${OPAL_CS_TEST_SOURCES}
    COMMENT "Compiling the C# binding tests"
    VERBATIM)
add_custom_command(
    OUTPUT ${OPAL_CS_OUT}/OpalLayoutDump.exe
    COMMAND ${OPAL_MCS} ${OPAL_MCS_FLAGS} -target:exe -r:${OPAL_CS_OUT}/Opal.dll
            -out:${OPAL_CS_OUT}/OpalLayoutDump.exe ${OPAL_CS_DIR}/tests/LayoutDump.cs
    DEPENDS ${OPAL_CS_OUT}/Opal.dll ${OPAL_CS_DIR}/tests/LayoutDump.cs
    COMMENT "Compiling the C# layout dumper"
    VERBATIM)

# Mono resolves DllImport("opal") through the assembly's dllmap first: point it at the built
# library so the tests never pick up an installed libopal.
file(GENERATE OUTPUT ${OPAL_CS_OUT}/Opal.dll.config CONTENT
"<configuration>
  <dllmap dll=\"opal\" target=\"$<TARGET_FILE:opal>\"/>
  <dllmap dll=\"opal_bake\" target=\"$<TARGET_FILE:opal_bake>\"/>
  <dllmap dll=\"opal_reference\" target=\"$<TARGET_FILE:opal_reference>\"/>
</configuration>
")

add_custom_target(opal_csharp ALL
    DEPENDS ${OPAL_CS_OUT}/Opal.dll ${OPAL_CS_OUT}/OpalBindingTests.exe ${OPAL_CS_OUT}/OpalLayoutDump.exe
    SOURCES ${OPAL_CS_SOURCES} generate.py)
# No dependency on the opal target: the assemblies load libopal only at run time (the tests need
# it built; `all` builds it), and the layout check needs no libopal at all.

add_executable(opal_csharp_layout_dump tests/layout_dump.c)
target_include_directories(opal_csharp_layout_dump PRIVATE ${PROJECT_SOURCE_DIR}/include ${OPAL_VULKAN_INCLUDE_DIR})
set_target_properties(opal_csharp_layout_dump PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_compile_options(opal_csharp_layout_dump PRIVATE -Wall -Wextra -Wpedantic)

# The environment Mono needs to load the built libopal. A sanitized libopal needs the ASan
# runtime first in the process (mono itself is not instrumented) and mono's exit leaks ignored.
set(OPAL_CS_TEST_ENV
    "LD_LIBRARY_PATH=$<TARGET_FILE_DIR:opal>"
    "MONO_PATH=${OPAL_CS_OUT}")
if(OPAL_SANITIZE)
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE opal_libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    if(opal_libasan AND IS_ABSOLUTE "${opal_libasan}")
        list(APPEND OPAL_CS_TEST_ENV "LD_PRELOAD=${opal_libasan}")
    endif()
    list(APPEND OPAL_CS_TEST_ENV "ASAN_OPTIONS=detect_leaks=0:handle_segv=0:allow_user_segv_handler=1")
endif()

add_test(NAME csharp_binding_tests
         COMMAND ${OPAL_MONO} --debug ${OPAL_CS_OUT}/OpalBindingTests.exe
         WORKING_DIRECTORY ${OPAL_CS_OUT})
set_tests_properties(csharp_binding_tests PROPERTIES
    ENVIRONMENT "${OPAL_CS_TEST_ENV}"
    LABELS "csharp;abi"
    TIMEOUT 120)

add_test(NAME csharp_layout_matches_c
         COMMAND ${Python3_EXECUTABLE} ${OPAL_CS_DIR}/tests/compare_layout.py
                 $<TARGET_FILE:opal_csharp_layout_dump> ${OPAL_MONO} ${OPAL_CS_OUT}/OpalLayoutDump.exe)
set_tests_properties(csharp_layout_matches_c PROPERTIES
    ENVIRONMENT "MONO_PATH=${OPAL_CS_OUT}"
    LABELS "csharp;abi"
    TIMEOUT 60)

set(OPAL_CS_GENERATE_ARGS -I ${OPAL_VULKAN_INCLUDE_DIR})
if(OPAL_CINDEX_PYTHON)
    add_custom_target(csharp_generate
        COMMAND ${OPAL_CINDEX_PYTHON} ${OPAL_CS_DIR}/generate.py ${OPAL_CS_GENERATE_ARGS}
        COMMENT "Regenerating bindings/csharp/Opal.Native.g.cs and tests/layout_dump.c from the headers"
        VERBATIM)
    add_test(NAME csharp_binding_up_to_date
             COMMAND ${OPAL_CINDEX_PYTHON} ${OPAL_CS_DIR}/generate.py --check ${OPAL_CS_GENERATE_ARGS})
    set_tests_properties(csharp_binding_up_to_date PROPERTIES LABELS "csharp;abi" TIMEOUT 120)
else()
    message(WARNING "No Python interpreter with clang.cindex (Debian: python3-clang) was found: the "
                    "csharp_binding_up_to_date test and the csharp_generate target are not available. "
                    "Set OPAL_CINDEX_PYTHON to such an interpreter.")
endif()
