// GLSL home of the shared sources (shaders/shared/*_body.h), in float.
#ifndef PBVR_METHOD_GLSL
#define PBVR_METHOD_GLSL
#define pbvr_real float
#define pbvr_vec3 vec3
#define pbvr_vec4 vec4
#define PBVR_SHARED
#define PBVR_CONST const
#include "shared/method_body.h"
#include "shared/random_body.h"
#include "shared/sampling_body.h"
#endif
