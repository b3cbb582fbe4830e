# WaterSurface simulation: the D2Q9 shallow-water lattice (float at run time, double for
# validation).
target_sources(opal_objects PRIVATE
    water/sim/lattice.cpp)
