// The formulas of docs/method.md, in the subset of C++20 and GLSL 4.60 both accept: scalars by
// value, no references or templates, literals through pbvr_real(...). GLSL includes this with
// pbvr_real = float (shaders/include/method.glsl); C++ includes it twice, as
// pbvr::method::f32 (bit-compatible with the device) and pbvr::method::f64 (the reference
// integrator), see core/method.h. No include guard: it is included once per precision.

// docs/method.md §5: opacity is clamped below 1 so -ln(1 - alpha) stays finite.
PBVR_CONST pbvr_real kAlphaMax = pbvr_real(0.9999);
PBVR_CONST pbvr_real kPi = pbvr_real(3.14159265358979323846);

PBVR_SHARED pbvr_real clamp_alpha(pbvr_real alpha) { return clamp(alpha, pbvr_real(0.0), kAlphaMax); }

// docs/method.md §1: extinction coefficient of a TF opacity alpha given per ray segment of length dt.
PBVR_SHARED pbvr_real sigma_from_alpha(pbvr_real alpha, pbvr_real dt) {
  return -log(pbvr_real(1.0) - clamp_alpha(alpha)) / dt;
}

// docs/method.md §3 step 3; patent claim 7, positive root: r = sqrt(-ln(1 - alpha) / (pi rho dt)).
PBVR_SHARED pbvr_real node_radius(pbvr_real alpha, pbvr_real rho, pbvr_real dt) {
  return sqrt(sigma_from_alpha(alpha, dt) / (kPi * rho));
}

// docs/method.md §5, surface cells: a slab as thick as the particle diameter holds one particle per
// node area A, so rho = 1 / (2 r A) and pi r^2 rho = sigma give r = 2 sigma A / pi.
PBVR_SHARED pbvr_real slab_radius(pbvr_real alpha, pbvr_real area, pbvr_real dt) {
  return pbvr_real(2.0) * sigma_from_alpha(alpha, dt) * area / kPi;
}

// The half-height of the view at view depth `depth`: the orthographic half-height, or
// depth tan(fovy / 2) in perspective. A pixel of an image `rows` high spans pixel_size() there.
PBVR_SHARED pbvr_real view_half_height(bool orthographic, pbvr_real half_height, pbvr_real tan_half_fovy,
                                       pbvr_real depth) {
  return orthographic ? half_height : depth * tan_half_fovy;
}
PBVR_SHARED pbvr_real pixel_size(pbvr_real half_view, pbvr_real rows) { return pbvr_real(2.0) * half_view / rows; }

// docs/method.md §4 step 2: particles of radius r have density rho = sigma / (pi r^2), so a region
// over which sigma integrates to sigma_volume expects sigma_volume / (pi r^2) of them.
PBVR_SHARED pbvr_real expected_cell_particles(pbvr_real sigma_volume, pbvr_real radius) {
  return sigma_volume / (kPi * radius * radius);
}

// The sigma table of process 2's count pass (core::sigma_table builds it, cell_particle_body.h
// reads it), in vec4 slots, for a TF table of n segments (n + 1 nodes):
// - slot 0: (1 / the prefix sums' fixed-point scale, 0, 0, 0);
// - then a sparse table of the nodes' sigma: level l of node k, the largest sigma of nodes
//   k ... k + 2^l - 1, in component l % 4 of slot sigma_levels_slot(n, l) + k;
// - then per node k three int64 pairs: the sums over the segments below k of the fixed-point
//   moments m0, k m0, k^2 m0, m1, k m1, m2, in that order (so a run of whole segments is a
//   difference of two prefixes, exact in integers).
PBVR_SHARED uint sigma_levels(uint n) { return uint(findMSB(n + 1u)) + 1u; }
PBVR_SHARED uint sigma_levels_slot(uint n, uint level) { return 1u + (level >> 2u) * (n + 1u); }
PBVR_SHARED uint sigma_prefix_slot(uint n, uint node) { return sigma_levels_slot(n, sigma_levels(n) + 3u) + 3u * node; }
PBVR_SHARED uint sigma_table_slots(uint n) { return sigma_prefix_slot(n, n + 1u); }
