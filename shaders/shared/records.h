// GPU records, declared once for C++ and GLSL (std430, 4-byte scalars only so both agree without
// padding rules, except RenderParams; C++ pins the layouts with static_assert in
// core/particles/gpu_records.h). Include guard: these are
// declared once per translation unit, in either language.
#ifndef PBVR_SHADERS_SHARED_RECORDS_H
#define PBVR_SHADERS_SHARED_RECORDS_H

#include "limits.h"

// One mesh node as the node-particle pass reads it (node_splat.comp reads it as two vec4: keep
// the order).
struct NodeRecord {
  float x;
  float y;
  float z;
  float scalar;          // S_i
  float measure;         // dimension 3: V_i (claim or dual); 2: the node's area; 1: its length
  uint dimension;        // of the cells the particle lives in; 0: no particle (unused, NaN, degenerate)
  uint corner_begin;     // the node's shares of its cells: corners[corner_begin .. + corner_count)
  uint corner_count;
};

// One share of a cell owned by a node: which cell and corner, as an entry of the node's alias
// table (Walker 1977, Vose 1991) over the weights V_E / k_E: after a uniform choice of entry j,
// its share is kept with probability `probability`, else its alias's. The alias is stored as
// its share, not its index, so a draw reads one entry.
struct CornerRecord {
  uint cell_corner;        // cell << 3 | local corner
  float probability;
  uint alias_cell_corner;  // the alias entry's cell_corner
};

struct CellRecord {
  uint type;   // VTK id
  uint first;  // first node in the connectivity
};

// One cell as the cell-particle passes read it (process 2).
struct CellParticleRecord {
  uint type;             // VTK id
  uint first;            // first node in the connectivity
  float volume;          // |V_E|
  float jacobian_bound;  // bound of |det J| / proposal density over the parametric domain
  float scalar;          // the cell's value, for cell fields
  uint usable;           // 0: no particles (zero volume, non-finite scalar, not a solid)
};

// What the count pass finds for a cell under the current TF (radius-independent).
struct CellCount {
  float sigma_volume;    // integral of sigma(S(x)) over the cell
  float sigma_max;       // max of sigma over the cell's scalar range
  uint burn_in;          // Metropolis steps for a total-variation distance below 1e-3
  uint pad;
};

// Everything a render pass needs besides buffers: camera, image, method parameters. Passes copy
// it once per thread from a storage buffer (shaders/include/params.glsl). Its layout is std430's
// (and std140's) and C++'s alike: each vec3 starts at a multiple of 16 bytes and is followed by a
// scalar.
struct RenderParams {
  vec3 eye;
  float tan_half_fovy;     // perspective
  vec3 forward;
  float half_height;       // orthographic: half the view height
  vec3 right;
  float aspect;            // width / height
  vec3 up;
  uint orthographic;       // 0 perspective, 1 orthographic
  uint width;              // pixels
  uint height;
  uint subpixel;           // L
  uint repetitions;        // R
  float dt;
  float radius_cap;        // in sample units (pixel / L)
  float near_depth;        // particles at or closer than this view depth are culled
  float line_radius;       // world radius of line (rod) particles; 0: line_radius_px
  float line_radius_px;    // rod radius in pixels when line_radius is 0
  float table_lo;          // transfer-function table range
  float table_hi;
  uint table_size;
  uint seed;
  uint shading;            // 1: Lambert shading from the node gradients
  // The pass's band of pixel rows [band_first_row, + band_rows): the rows its sample buffers hold
  // (the whole image, unless one repetition's samples exceed the per-pass budget, vk/projector.h).
  uint band_first_row;
  uint band_rows;
  vec3 background;
  uint sample_count;       // W L x H L: samples per repetition
  float cell_radius;       // process 2: the particle radius (world), after the budget's scaling
  uint sampler_kind;       // process 2: kSamplerUniform, kSamplerMetropolis, kSamplerRejection
  uint cell_field;         // process 2: 1 when the scalar is per cell
  uint max_per_cell;       // process 2: cap on particles of one cell in one repetition
  // Process 1: 1 when the TF is read at each particle's scalar, interpolated at its position in
  // its cell; 0 at its node's scalar (docs/method.md §3).
  uint node_tf_at_particle;
  uint pad0, pad1, pad2;   // the struct's size a multiple of 16 bytes (std430 arrays of it)
};

// Per-dispatch values (push constants).
struct PassConstants {
  uint repetition_base;  // first repetition of this pass
  uint reps_in_pass;     // repetitions this pass fills / reads: the samples' interleave (samples.glsl)
  uint item_offset;      // first node (or cell) of this dispatch, for meshes beyond one dispatch
  uint item_count;
  uint sample_buffer;    // process 2's generation: which of the pass's sample buffers
  uint pad0;             // the addresses at a multiple of 8 bytes
  // The mesh arrays' device addresses by slot (PBVR_ARRAY_*): the array itself, or the list of
  // its segments (vk/array.h, shaders/include/arrays.glsl). 0 where a pass reads no such array.
  uint64_t arrays[PBVR_ARRAY_SLOTS];
};

// Statistics the passes count (atomics), summed over a whole render: 64-bit, since nodes x
// repetitions passes 2^32 (10M nodes at R = 512). Every shader that includes this file enables
// 64-bit integer types.
struct RenderCounters {
  uint64_t drawn;
  uint64_t capped;
  uint64_t culled;
  uint64_t skipped_alpha;
  uint64_t samples_tested;  // footprint samples tested for coverage (the splat's work: particles/s alone
                            // hides their size)
  uint large;  // this pass: particles queued for large_splat.comp (may exceed the queue's length)
};

// A particle whose footprint is splatted by large_splat.comp, one workgroup per particle.
struct LargeParticle {
  float center[3];
  float radius;          // before the cap, as footprint() takes it
  uint payload;
  uint sample_buffer;    // which of the pass's sample buffers
  uint pad0;
  uint pad1;
};

#endif
