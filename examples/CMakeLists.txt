# The C example hosts double as the README's integration tutorials; ctest runs each.
foreach(example host_gl_osmesa host_vulkan_headless prt_host_gl particles_host_gl)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${example}.c)
        add_executable(${example} ${example}.c)
        set_target_properties(${example} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
        target_compile_options(${example} PRIVATE -Wall -Wextra -pedantic)
        target_include_directories(${example} PRIVATE ${OPAL_VULKAN_INCLUDE_DIR})
        target_link_libraries(${example} PRIVATE opal m)
        add_test(NAME example_${example} COMMAND ${example} ${CMAKE_CURRENT_BINARY_DIR}/${example}.png)
        set_tests_properties(example_${example} PROPERTIES LABELS "example;gpu")
    endif()
endforeach()
foreach(example host_gl_osmesa prt_host_gl particles_host_gl)
    if(TARGET ${example})
        target_link_libraries(${example} PRIVATE PkgConfig::OSMESA)
    endif()
endforeach()
if(TARGET prt_host_gl)
    set_tests_properties(example_prt_host_gl PROPERTIES COMMAND
        "$<TARGET_FILE:prt_host_gl>;${CMAKE_CURRENT_BINARY_DIR}/prt_host_gl.png;${CMAKE_CURRENT_BINARY_DIR}/prt_host_gl.opalprt")
endif()
if(TARGET host_vulkan_headless)
    target_link_libraries(host_vulkan_headless PRIVATE ${OPAL_VULKAN_LOADER})
    # The example enables no layer itself (it is a tutorial); the test injects the validation
    # layer through the loader, whose default reporter prints every message: any fails the test.
    set_tests_properties(example_host_vulkan_headless PROPERTIES
        ENVIRONMENT "VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation"
        FAIL_REGULAR_EXPRESSION "Validation (Error|Warning)|VUID-")
endif()
