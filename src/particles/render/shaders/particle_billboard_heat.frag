#version 450
#extension GL_GOOGLE_include_directive : require
// The particle billboard fragment (particle_billboard_main.glsl): fire colour plus heat (MRT).
#define PARTICLE_COLOR_OUTPUT 0
#define PARTICLE_HEAT_OUTPUT 1
#define PARTICLE_FULL
#include "particle_billboard_main.glsl"
