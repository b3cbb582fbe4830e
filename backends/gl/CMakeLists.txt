# OpenGL 4.5 core backend. Every GL function is loaded through the host's get_proc_address, so
# nothing here links libGL or libOSMesa (only glcorearb.h's types and enums are used).
target_sources(opal_objects PRIVATE
    gl_commands.cpp
    gl_device.cpp
    gl_formats.cpp
    gl_frame.cpp
    gl_functions.cpp
    gl_pipelines.cpp
    gl_resources.cpp
    gl_state.cpp)
