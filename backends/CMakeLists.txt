add_subdirectory(null)
add_subdirectory(gl)
add_subdirectory(vulkan)
