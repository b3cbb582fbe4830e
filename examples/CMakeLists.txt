# The C example hosts double as the README's integration tutorials; ctest runs each.
foreach(example host_gl_osmesa host_vulkan_headless prt_host_gl particles_host_gl prt_host_vulkan particles_host_vulkan)
    add_executable(${example} ${example}.c)
    set_target_properties(${example} PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
    target_compile_options(${example} PRIVATE -Wall -Wextra -pedantic)
    target_include_directories(${example} PRIVATE ${OPAL_VULKAN_INCLUDE_DIR})
    target_link_libraries(${example} PRIVATE opal m)
    set(arguments ${CMAKE_CURRENT_BINARY_DIR}/${example}.png)
    if(example MATCHES "^prt_")
        # The PRT examples bake their transfer (libopal_bake), save the asset to this path
        # and load it back.
        target_link_libraries(${example} PRIVATE opal_bake)
        list(APPEND arguments ${CMAKE_CURRENT_BINARY_DIR}/${example}.opalprt)
    endif()
    add_test(NAME example_${example} COMMAND ${example} ${arguments})
    set_tests_properties(example_${example} PROPERTIES LABELS "example;gpu")
endforeach()
foreach(example host_gl_osmesa prt_host_gl particles_host_gl)
    target_link_libraries(${example} PRIVATE PkgConfig::OSMESA)
endforeach()
foreach(example host_vulkan_headless prt_host_vulkan particles_host_vulkan)
    if(TARGET ${example})
        target_link_libraries(${example} PRIVATE ${OPAL_VULKAN_LOADER})
        # The examples enable no layer themselves (they are tutorials); the tests inject the
        # validation layer through the loader, with synchronization validation turned on (the
        # layer reads VK_LAYER_ENABLES), and its default reporter prints every message: any fails
        # the test.
        set_tests_properties(example_${example} PROPERTIES
            ENVIRONMENT "VK_INSTANCE_LAYERS=VK_LAYER_KHRONOS_validation;VK_LAYER_ENABLES=VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT"
            FAIL_REGULAR_EXPRESSION "Validation (Error|Warning)|VUID-|SYNC-HAZARD")
    endif()
endforeach()
if(TARGET particles_host_vulkan)
    # The engine's own scene shaders, compiled to SPIR-V arrays (uint32_t explosion_scene_vert[],
    # explosion_scene_frag[]) that the example includes.
    foreach(stage vert frag)
        set(spirv ${CMAKE_CURRENT_BINARY_DIR}/explosion_scene_${stage}.h)
        add_custom_command(OUTPUT ${spirv}
            COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 --vn explosion_scene_${stage} -o ${spirv}
                    ${CMAKE_CURRENT_SOURCE_DIR}/shaders/explosion_scene.${stage}
            DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/explosion_scene.${stage}
            COMMENT "Compiling examples/shaders/explosion_scene.${stage} to SPIR-V"
            VERBATIM)
        target_sources(particles_host_vulkan PRIVATE ${spirv})
    endforeach()
    target_include_directories(particles_host_vulkan PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
endif()
