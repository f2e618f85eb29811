// The render parameters (shaders/shared/records.h RenderParams) as every pass reads them: a
// uniform buffer at binding 0 (vk::kParamsBinding).
#ifndef PBVR_PARAMS_GLSL
#define PBVR_PARAMS_GLSL
layout(std140, binding = 0) uniform Params { RenderParams params; };
#endif
