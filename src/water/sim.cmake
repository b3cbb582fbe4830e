# WaterSurface simulation: the D2Q9 shallow-water lattice, its world-units layer with
# sub-stepping and edits, batched surface queries and rigid-body coupling (float at run time,
# double for validation).
target_sources(opal_objects PRIVATE
    water/sim/coupling.cpp
    water/sim/lattice.cpp
    water/sim/queries.cpp
    water/sim/simulation.cpp)
