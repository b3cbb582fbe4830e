# ParticleFX rendering: particle batches drawn as spherical (or planar) billboards on a
# backend, and their C ABI (opal_particles.h, RENDERING section). Shaders in
# particles/render/shaders/ are found by src/shaders/CMakeLists.txt's glob.
target_sources(opal_objects PRIVATE
    particles/render/renderer.cpp
    particles/render/detail_volume.cpp
    capi/opal_particles_render_api.cpp)
