# Compiles every shader under src/*/shaders/ and src/*/*/shaders/ (module parts, e.g.
# src/prt/runtime/shaders/) at build time: the Vulkan variant to SPIR-V, the
# GL variant (includes resolved) validated in OpenGL mode. Any shader error fails the build.
# SPIR-V targets Vulkan 1.2 (SPIR-V 1.5): 1.3's SPIR-V 1.6 declares compute workgroup sizes with
# LocalSizeId, which would oblige hosts to enable the maintenance4 feature.
file(GLOB OPAL_SHADER_SOURCES CONFIGURE_DEPENDS
    ${PROJECT_SOURCE_DIR}/src/*/shaders/*.vert
    ${PROJECT_SOURCE_DIR}/src/*/shaders/*.frag
    ${PROJECT_SOURCE_DIR}/src/*/shaders/*.comp
    ${PROJECT_SOURCE_DIR}/src/*/*/shaders/*.vert
    ${PROJECT_SOURCE_DIR}/src/*/*/shaders/*.frag
    ${PROJECT_SOURCE_DIR}/src/*/*/shaders/*.comp)
file(GLOB OPAL_SHADER_INCLUDES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/shaders/*.glsl ${PROJECT_SOURCE_DIR}/src/*/shaders/*.glsl
    ${PROJECT_SOURCE_DIR}/src/*/*/shaders/*.glsl)
set(embed_script ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.py)
set(out_dir ${CMAKE_CURRENT_BINARY_DIR}/compiled)
set(embed_args)
set(embed_deps)
foreach(source IN LISTS OPAL_SHADER_SOURCES)
    file(RELATIVE_PATH name ${PROJECT_SOURCE_DIR}/src ${source})
    string(REPLACE "/" "_" flat ${name})
    get_filename_component(ext ${source} LAST_EXT)
    string(SUBSTRING ${ext} 1 -1 stage)
    set(gl_variant ${out_dir}/${flat}.gl.glsl)
    set(spirv ${out_dir}/${flat}.spv)
    add_custom_command(OUTPUT ${gl_variant} ${spirv}
        COMMAND ${CMAKE_COMMAND} -E make_directory ${out_dir}
        COMMAND ${Python3_EXECUTABLE} ${embed_script} resolve ${source} ${gl_variant} ${CMAKE_CURRENT_SOURCE_DIR}
        COMMAND ${GLSLANG_VALIDATOR} -S ${stage} ${gl_variant}
        COMMAND ${GLSLANG_VALIDATOR} -V --target-env vulkan1.2 -I${CMAKE_CURRENT_SOURCE_DIR} -S ${stage} -o ${spirv} ${source}
        DEPENDS ${source} ${OPAL_SHADER_INCLUDES} ${embed_script}
        COMMENT "Compiling shader ${name} (GL check + SPIR-V)"
        VERBATIM)
    list(APPEND embed_args "${name}=${gl_variant}=${spirv}")
    list(APPEND embed_deps ${gl_variant} ${spirv})
endforeach()
set(embedded ${CMAKE_CURRENT_BINARY_DIR}/opal_embedded_shaders.cpp)
add_custom_command(OUTPUT ${embedded}
    COMMAND ${Python3_EXECUTABLE} ${embed_script} embed ${embedded} ${embed_args}
    DEPENDS ${embed_deps} ${embed_script}
    COMMENT "Embedding ${CMAKE_CURRENT_LIST_DIR} shaders"
    VERBATIM)
# The rule lives in this directory, so a target here drives it; opal_objects (top level)
# compiles the result.
add_custom_target(opal_shaders DEPENDS ${embedded})
add_dependencies(opal_objects opal_shaders)
target_sources(opal_objects PRIVATE ${embedded})
