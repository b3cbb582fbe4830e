# The Vulkan 1.3 backend. Every entry point is loaded through the host's vkGetInstanceProcAddr,
# so these sources see no Vulkan prototypes and libopal never links libvulkan.
set(opal_vulkan_sources
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_functions.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_formats.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_device.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_memory.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_sync.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_resources.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_pipelines.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_commands.cpp
    ${CMAKE_CURRENT_SOURCE_DIR}/vulkan_frame.cpp)
set_source_files_properties(${opal_vulkan_sources} PROPERTIES COMPILE_DEFINITIONS VK_NO_PROTOTYPES)
target_sources(opal_objects PRIVATE ${opal_vulkan_sources})
