# ParticleFX (opal_particles.h): run time only (no bakers), plus the CPU reference renderers
# (opal_particles_reference.h) for libopal_reference. Each part of src/particles/ lists its
# sources in its own fragment, so the parts grow independently.
foreach(part optics render sim)
    include(${CMAKE_CURRENT_LIST_DIR}/${part}.cmake)
endforeach()
