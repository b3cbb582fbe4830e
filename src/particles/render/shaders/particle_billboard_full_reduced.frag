#version 450
#extension GL_GOOGLE_include_directive : require
// The particle billboard fragment (particle_billboard_main.glsl): colour with the detail volume and the
// LINEAR profile, reduced-resolution pass.
#define PARTICLE_COLOR_OUTPUT 0
#define PARTICLE_FULL
#define PARTICLE_REDUCED
#include "particle_billboard_main.glsl"
