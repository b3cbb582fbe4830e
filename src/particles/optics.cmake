# ParticleFX optics: the per-particle optical model, phase functions, black-body colour and
# depth linearisation on the CPU, and their C ABI (opal_particles.h, OPTICS section).
target_sources(opal_objects PRIVATE
    particles/optics/opacity.cpp
    particles/optics/phase.cpp
    particles/optics/blackbody.cpp
    particles/optics/depth.cpp
    particles/optics/shading.cpp
    capi/particle_optics_checks.cpp
    capi/opal_particles_optics_api.cpp)
# The CPU reference renderers the particle renderers are tested against
# (opal_particles_reference.h): libopal_reference, over its own copy of the optical model and
# the optics' argument checks.
target_sources(opal_reference_objects PRIVATE
    particles/optics/reference.cpp
    capi/opal_particles_reference_api.cpp)
list(APPEND OPAL_REFERENCE_CORE_SOURCES
    particles/optics/opacity.cpp
    particles/optics/phase.cpp
    particles/optics/shading.cpp
    capi/particle_optics_checks.cpp)
