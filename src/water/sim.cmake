# WaterSurface simulation: the D2Q9 shallow-water lattice and its world-units layer with
# sub-stepping and edits (float at run time, double for validation), and rigid-body coupling.
target_sources(opal_objects PRIVATE
    water/sim/coupling.cpp
    water/sim/lattice.cpp
    water/sim/simulation.cpp)
