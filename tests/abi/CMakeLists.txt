# ABI and packaging tests:
#   exported_symbols     libopal, libopal_bake and libopal_reference (exported_symbols_bake,
#                        _reference) export the OPAL_API functions between them, each exactly
#                        its own; none links GL/Vulkan; SONAMEs
#   headers_c99          every public header compiles alone and together as C99, -Werror; no
#                        public header includes opal_particles_reference.h
#   headers_cxx17        the same as C++17
#   id_ranges            each header's structure types and message ids lie in its owner's range
#   message_ids_used     every declared message id is raised by the code and asserted by a test
#   packaging_consumer   cmake --install into a temporary prefix, then examples/consumer (the
#                        runtime-only consumer and the reference consumer) built out of tree with
#                        find_package(Opal) and with pkg-config, all run

find_program(OPAL_NM NAMES ${CMAKE_NM} nm REQUIRED)
find_program(OPAL_READELF NAMES ${CMAKE_READELF} readelf REQUIRED)
find_program(OPAL_PKG_CONFIG NAMES pkg-config pkgconf)

set(OPAL_ABI_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Each library against the other two: every declared function is exported by exactly one.
# libopal exports none of the CPU references, libopal_reference exactly those of their header;
# neither needs Embree or TBB.
add_test(NAME exported_symbols
         COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/check_exports.py
                 --library $<TARGET_FILE:opal>
                 --other-library $<TARGET_FILE:opal_bake> --other-library $<TARGET_FILE:opal_reference>
                 --include-dir ${PROJECT_SOURCE_DIR}/include
                 --foreign-header opal_particles_reference.h
                 --soname $<TARGET_SONAME_FILE_NAME:opal>
                 --forbid-needed "embree|tbb"
                 --nm ${OPAL_NM} --readelf ${OPAL_READELF}
                 --version-script ${PROJECT_SOURCE_DIR}/cmake/opal.map)
add_test(NAME exported_symbols_bake
         COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/check_exports.py
                 --library $<TARGET_FILE:opal_bake>
                 --other-library $<TARGET_FILE:opal> --other-library $<TARGET_FILE:opal_reference>
                 --include-dir ${PROJECT_SOURCE_DIR}/include
                 --foreign-header opal_particles_reference.h
                 --soname $<TARGET_SONAME_FILE_NAME:opal_bake>
                 --nm ${OPAL_NM} --readelf ${OPAL_READELF}
                 --version-script ${PROJECT_SOURCE_DIR}/cmake/opal_bake.map)
add_test(NAME exported_symbols_reference
         COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/check_exports.py
                 --library $<TARGET_FILE:opal_reference>
                 --other-library $<TARGET_FILE:opal> --other-library $<TARGET_FILE:opal_bake>
                 --include-dir ${PROJECT_SOURCE_DIR}/include
                 --header opal_particles_reference.h
                 --soname $<TARGET_SONAME_FILE_NAME:opal_reference>
                 --forbid-needed "embree|tbb"
                 --nm ${OPAL_NM} --readelf ${OPAL_READELF}
                 --version-script ${PROJECT_SOURCE_DIR}/cmake/opal_reference.map)
set_tests_properties(exported_symbols exported_symbols_bake exported_symbols_reference PROPERTIES
                     LABELS "abi" TIMEOUT 60)

# The headers are checked with the project's compilers and, when installed, with the other of
# GCC/Clang as well: consumers use both.
set(opal_header_c_compilers --compiler ${CMAKE_C_COMPILER})
set(opal_header_cxx_compilers --compiler ${CMAKE_CXX_COMPILER})
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
    find_program(OPAL_ALT_CC clang)
    find_program(OPAL_ALT_CXX clang++)
else()
    find_program(OPAL_ALT_CC gcc)
    find_program(OPAL_ALT_CXX g++)
endif()
if(OPAL_ALT_CC)
    list(APPEND opal_header_c_compilers --compiler ${OPAL_ALT_CC})
endif()
if(OPAL_ALT_CXX)
    list(APPEND opal_header_cxx_compilers --compiler ${OPAL_ALT_CXX})
endif()

add_test(NAME headers_c99
         COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/check_headers.py --lang c ${opal_header_c_compilers}
                 --include-dir ${PROJECT_SOURCE_DIR}/include -I ${OPAL_VULKAN_INCLUDE_DIR}
                 --work-dir ${CMAKE_CURRENT_BINARY_DIR}/headers_c99
                 --included-by-none opal_particles_reference.h)
add_test(NAME headers_cxx17
         COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/check_headers.py --lang c++ ${opal_header_cxx_compilers}
                 --include-dir ${PROJECT_SOURCE_DIR}/include -I ${OPAL_VULKAN_INCLUDE_DIR}
                 --work-dir ${CMAKE_CURRENT_BINARY_DIR}/headers_cxx17
                 --included-by-none opal_particles_reference.h)
add_test(NAME id_ranges
         COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/check_ranges.py --include-dir ${PROJECT_SOURCE_DIR}/include)
# Every message id of every public header (opal.h's and the modules' own: opal_prt.h,
# opal_particles.h) is raised by the code and asserted by a test.
add_test(NAME message_ids_used
         COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/check_message_ids.py --source-dir ${PROJECT_SOURCE_DIR})
set_tests_properties(headers_c99 headers_cxx17 id_ranges message_ids_used PROPERTIES LABELS "abi" TIMEOUT 120)

if(OPAL_PKG_CONFIG)
    set(opal_packaging_args
        --build-dir ${PROJECT_BINARY_DIR}
        --source-dir ${PROJECT_SOURCE_DIR}
        --work-dir ${CMAKE_CURRENT_BINARY_DIR}/packaging_consumer
        --libdir ${CMAKE_INSTALL_LIBDIR}
        --version ${PROJECT_VERSION}
        --soname $<TARGET_SONAME_FILE_NAME:opal>
        --reference-soname $<TARGET_SONAME_FILE_NAME:opal_reference>
        --generator ${CMAKE_GENERATOR}
        --c-compiler ${CMAKE_C_COMPILER}
        --cmake ${CMAKE_COMMAND})
    if(CMAKE_MAKE_PROGRAM)
        list(APPEND opal_packaging_args --make-program ${CMAKE_MAKE_PROGRAM})
    endif()
    get_property(opal_multi_config GLOBAL PROPERTY GENERATOR_IS_MULTI_CONFIG)
    if(opal_multi_config)
        list(APPEND opal_packaging_args --config $<CONFIG>)
    endif()
    add_test(NAME packaging_consumer
             COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/packaging_consumer.py ${opal_packaging_args})
    set_tests_properties(packaging_consumer PROPERTIES LABELS "abi;packaging" TIMEOUT 300)
    if(OPAL_SANITIZE)
        # The consumer is not instrumented; the ASan runtime arrives through libopal's NEEDED.
        set_tests_properties(packaging_consumer PROPERTIES
            ENVIRONMENT "ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0")
    endif()
else()
    message(WARNING "pkg-config not found: the packaging_consumer test is not available")
endif()

# The frozen ABI: a host compiled against the public headers as released (tests/abi/frozen/
# <version>/, never edited) runs against today's library with canary bytes after every struct;
# and every released struct keeps its layout (size and field offsets; growth by appending only).
# The host is a game: it calls libopal's functions only (none of the bakers or of the CPU
# reference renderers, which 0.1 declared in opal_particles.h), so it links libopal alone.
foreach(version 0.1.0)
    string(REPLACE "." "_" id ${version})
    add_executable(opal_frozen_consumer_${id} frozen_consumer.c)
    target_include_directories(opal_frozen_consumer_${id} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/frozen/${version}
                               ${OPAL_VULKAN_INCLUDE_DIR})
    target_link_libraries(opal_frozen_consumer_${id} PRIVATE $<TARGET_LINKER_FILE:opal>)
    add_dependencies(opal_frozen_consumer_${id} opal)
    set_target_properties(opal_frozen_consumer_${id} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF
                          BUILD_RPATH $<TARGET_FILE_DIR:opal>)
    target_compile_options(opal_frozen_consumer_${id} PRIVATE -Wall -Wextra -Wpedantic -Werror)
    add_test(NAME abi_frozen_headers_${id} COMMAND opal_frozen_consumer_${id})
    add_test(NAME struct_layout_baseline_${id}
             COMMAND ${Python3_EXECUTABLE} ${OPAL_ABI_DIR}/check_layout.py
                     --baseline ${OPAL_ABI_DIR}/layout-${version}.txt --dump $<TARGET_FILE:opal_csharp_layout_dump>)
    set_tests_properties(abi_frozen_headers_${id} struct_layout_baseline_${id} PROPERTIES LABELS "abi" TIMEOUT 60)
endforeach()
