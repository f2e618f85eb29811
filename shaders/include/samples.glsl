// The sample buffers: K repetitions of W L x H L packed (depth, payload) values (method.md §2),
// 0xFFFFFFFFFFFFFFFF where nothing was drawn. The payload is the particle's packed colour
// (table_body.h pack_color), computed once per node in the splat pass, so accumulating needs no
// table lookups.
#ifndef PBVR_SAMPLES_GLSL
#define PBVR_SAMPLES_GLSL

const uint64_t kEmptySample = 0xFFFFFFFFFFFFFFFFul;

uint64_t pack_sample(float depth, uint payload) { return (uint64_t(floatBitsToUint(depth)) << 32) | uint64_t(payload); }
float sample_depth(uint64_t v) { return uintBitsToFloat(uint(v >> 32)); }
uint sample_payload(uint64_t v) { return uint(v & 0xFFFFFFFFul); }

#endif
