#version 450
#extension GL_GOOGLE_include_directive : require
// The particle billboard fragment (particle_billboard_main.glsl): heat only (HEAT batches).
#define PARTICLE_HEAT_OUTPUT 0
#define PARTICLE_FULL
#include "particle_billboard_main.glsl"
