# WaterSurface: so far only the CPU lattice-Boltzmann shallow-water solver core (internal, no
# C API yet). Each part of src/water/ lists its sources in its own fragment.
foreach(part sim)
    include(${CMAKE_CURRENT_LIST_DIR}/${part}.cmake)
endforeach()
