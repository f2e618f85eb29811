// Limits shared by C++ and GLSL (the common subset: #define constants only).
#ifndef PBVR_SHADERS_SHARED_LIMITS_H
#define PBVR_SHADERS_SHARED_LIMITS_H

// Threads per compute workgroup for 1-D passes.
#define PBVR_WORKGROUP_SIZE 64

// Threads of the workgroup that scans the block totals of process 2.
#define PBVR_SCAN_SIZE 256

// Process 2 counts a repetition's particles in runs of this many consecutive cells, one thread
// per run with a serial prefix (a workgroup scan's barriers cost lavapipe more than the counting).
#define PBVR_CELL_RUN 16
// A bucket of process 2's index (cell_scan_blocks.comp) that no run wrote.
#define PBVR_BUCKET_UNSET 0xFFFFFFFFu

// Loop iterations one shader invocation may spend, all its loops together. llvmpipe (lavapipe)
// stops every loop of an invocation, silently, once the iterations of its SIMD group reach 65535
// (gallivm's LP_MAX_TGSI_LOOP_ITERATIONS); pbvr's shaders stay below half of that, so no
// particle is ever cut short. Particles too large to splat within it go to large_splat.comp.
#define PBVR_LOOP_BUDGET 32768

// Repetitions per pass at most: accumulate.comp loops over K x L^2 samples per pixel (L <= 8)
// and node_splat.comp over K particles per node.
#define PBVR_MAX_REPS_PER_PASS 64

// Specialisation constant ids (vk/projector.h depth_test_constant, vk/node_renderer.cpp).
#define PBVR_SPEC_LOAD_BEFORE_ATOMIC 0
#define PBVR_SPEC_CELL_TYPE 1
#define PBVR_SPEC_CELL_NODES 2
#define PBVR_SPEC_SEGMENTED 3
#define PBVR_SPEC_SEGMENT_LOG2 4

// The mesh-sized arrays (vk/array.h): the passes read them through buffer device addresses, so
// no array is bound to a descriptor and none is limited by maxStorageBufferRange. A slot is an
// array's place in PassConstants::arrays.
#define PBVR_ARRAY_NODES 0
#define PBVR_ARRAY_CORNERS 1
#define PBVR_ARRAY_CELLS 2
#define PBVR_ARRAY_CONNECTIVITY 3
#define PBVR_ARRAY_GRADIENTS 4
#define PBVR_ARRAY_KEYS 5
#define PBVR_ARRAY_ORDER 6
#define PBVR_ARRAY_COUNTS 7
#define PBVR_ARRAY_PREFIX 8
#define PBVR_ARRAY_BLOCKS 9
// The projector's per-pixel arrays (accumulate.comp, resolve.comp).
#define PBVR_ARRAY_SUMS 10
#define PBVR_ARRAY_RGBA 11
#define PBVR_ARRAY_DEPTH 12
#define PBVR_ARRAY_SLOTS 13

// Threads of the workgroup that splats one large particle: a footprint of the whole sample
// buffer of a pass (64 MiB: 8M samples) then costs each thread 32768 iterations.
#define PBVR_LARGE_SPLAT_SIZE 256

#endif
