// The mesh arrays (vk/array.h), read through buffer device addresses: pass.arrays[slot] is the
// array's address, or, when the renderer had to split an array (kSegmented), the address of the
// list of its segments. A segment holds 2^(kSegmentLog2 - stride_log2) elements, stride_log2 =
// ceil(log2(stride)), so no element straddles two (vk::segment_shift is the C++ side). Needs
// `pass` (PassConstants) and GL_EXT_buffer_reference.
#ifndef PBVR_ARRAYS_GLSL
#define PBVR_ARRAYS_GLSL

// Set when any array of the renderer has more than one segment: only then does an access read
// the segment list (one more load), so meshes that fit one segment pay nothing.
layout(constant_id = PBVR_SPEC_SEGMENTED) const bool kSegmented = false;
layout(constant_id = PBVR_SPEC_SEGMENT_LOG2) const uint kSegmentLog2 = 31u;

layout(buffer_reference, std430, buffer_reference_align = 8) readonly buffer SegmentList { uint64_t segment[]; };

uint64_t element_address(uint slot, uint i, uint stride, uint stride_log2) {
  uint64_t base = pass.arrays[slot];
  if (!kSegmented) return base + uint64_t(i) * uint64_t(stride);
  uint shift = kSegmentLog2 - stride_log2;
  return SegmentList(base).segment[i >> shift] + uint64_t(i & ((1u << shift) - 1u)) * uint64_t(stride);
}

// One element of each record type, read-only or written.
layout(buffer_reference, std430, buffer_reference_align = 16) readonly buffer NodeWords { vec4 words[2]; };
layout(buffer_reference, std430, buffer_reference_align = 16) readonly buffer NodeElement { NodeRecord value; };
layout(buffer_reference, std430, buffer_reference_align = 4) readonly buffer CornerElement { CornerRecord value; };
layout(buffer_reference, std430, buffer_reference_align = 4) readonly buffer CellElement { CellRecord value; };
layout(buffer_reference, std430, buffer_reference_align = 4) readonly buffer CellParticleElement { CellParticleRecord value; };
layout(buffer_reference, std430, buffer_reference_align = 16) readonly buffer Vec4Element { vec4 value; };
layout(buffer_reference, std430, buffer_reference_align = 4) buffer CountElement { CellCount value; };
layout(buffer_reference, std430, buffer_reference_align = 4) buffer UintElement { uint value; };
layout(buffer_reference, std430, buffer_reference_align = 16) buffer Vec4Out { vec4 value; };
layout(buffer_reference, std430, buffer_reference_align = 4) buffer FloatOut { float value; };

NodeWords node_words_at(uint i) { return NodeWords(element_address(PBVR_ARRAY_NODES, i, 32u, 5u)); }
NodeRecord node_record_at(uint i) { return NodeElement(element_address(PBVR_ARRAY_NODES, i, 32u, 5u)).value; }
CornerRecord corner_at(uint c) { return CornerElement(element_address(PBVR_ARRAY_CORNERS, c, 12u, 4u)).value; }
CellRecord cell_record_at(uint e) { return CellElement(element_address(PBVR_ARRAY_CELLS, e, 8u, 3u)).value; }
CellParticleRecord cell_particle_record_at(uint e) {
  return CellParticleElement(element_address(PBVR_ARRAY_CELLS, e, 24u, 5u)).value;
}
uint connectivity_at(uint k) { return UintElement(element_address(PBVR_ARRAY_CONNECTIVITY, k, 4u, 2u)).value; }
vec4 gradient_at(uint i) { return Vec4Element(element_address(PBVR_ARRAY_GRADIENTS, i, 16u, 4u)).value; }
uint key_at(uint i) { return UintElement(element_address(PBVR_ARRAY_KEYS, i, 4u, 2u)).value; }
uint order_at(uint i) { return UintElement(element_address(PBVR_ARRAY_ORDER, i, 4u, 2u)).value; }
CountElement count_element(uint e) { return CountElement(element_address(PBVR_ARRAY_COUNTS, e, 16u, 4u)); }
UintElement prefix_element(uint e) { return UintElement(element_address(PBVR_ARRAY_PREFIX, e, 4u, 2u)); }
UintElement block_element(uint b) { return UintElement(element_address(PBVR_ARRAY_BLOCKS, b, 4u, 2u)); }
// Per pixel: (sum of colours, number of hits) at 2 pixel, (sum of hit depths, 0, 0, 0) at 2 pixel + 1.
Vec4Out sum_element(uint i) { return Vec4Out(element_address(PBVR_ARRAY_SUMS, i, 16u, 4u)); }
Vec4Out rgba_element(uint pixel) { return Vec4Out(element_address(PBVR_ARRAY_RGBA, pixel, 16u, 4u)); }
FloatOut depth_element(uint pixel) { return FloatOut(element_address(PBVR_ARRAY_DEPTH, pixel, 4u, 2u)); }

#endif
