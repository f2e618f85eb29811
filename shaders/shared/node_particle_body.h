// Process 1's particle of one node in one repetition (docs/method.md §3; patent claims 1-3, 6, 7),
// shared by C++ and GLSL. Its position is drawn from a hash of (node, repetition, seed) uniformly
// in the node's share of one of its cells, picked with probability V_E / k_E / V_i^dual, so the
// particles of a repetition are independent and their average over repetitions converges to the
// integral instead of freezing on the lattice. Its opacity, radius and colour come through the TF
// table (so a TF change re-runs only the projection) from the scalar interpolated at that point
// with the cell's shape functions (params.node_tf_at_particle), or from the node's own scalar.
// Needs in scope: `params`, node_at(i), node_point(i) (position and scalar alone: CPU
// implementations gather whole structs field by field), corner_at(c), cell_at(e),
// connectivity_at(k) and table_body.h. No include guard.

PBVR_CONST uint kParticleDrawn = 0u;
PBVR_CONST uint kNoParticle = 1u;     // the node has none (unused, NaN, degenerate cells)
PBVR_CONST uint kAlphaZero = 2u;      // its opacity is 0
PBVR_CONST uint kRodNotDrawn = 3u;    // a line node whose draw (probability alpha) failed

// What the TF decides for a node, the same in every repetition: opacity and radius (read at the
// node; read at each particle, only whether the node can have a visible one).
struct NodeParticleSize {
  pbvr_real alpha;
  pbvr_real radius;  // rods: 0 when the radius is given in pixels (set per position)
  uint status;
};

struct NodeParticle {
  pbvr_vec3 center;
  pbvr_real radius;
  pbvr_real scalar;  // what its colour comes from: at its position, or its node's
  uint status;
};

// The world point and the scalar at parametric pc in a cell: sum of N_k(pc) (x_k, s_k) over the
// cell's nodes, with constant indices (reads of a 4-node cell stop at 4).
PBVR_SHARED pbvr_vec4 cell_point(CellRecord cell, pbvr_vec3 pc) {
  ShapeWeights w = shape_weights(int(cell.type), pc);
  int count = nodes_per_type(int(cell.type));
  pbvr_vec4 x = w.n[0] * node_point(connectivity_at(cell.first));
  x += w.n[1] * node_point(connectivity_at(cell.first + 1u));
  if (count > 2) x += w.n[2] * node_point(connectivity_at(cell.first + 2u));
  if (count > 3) x += w.n[3] * node_point(connectivity_at(cell.first + 3u));
  if (count > 4) {
    x += w.n[4] * node_point(connectivity_at(cell.first + 4u));
    if (count > 5) x += w.n[5] * node_point(connectivity_at(cell.first + 5u));
    if (count > 6) {
      x += w.n[6] * node_point(connectivity_at(cell.first + 6u));
      x += w.n[7] * node_point(connectivity_at(cell.first + 7u));
    }
  }
  return x;
}

// Whether the TF is anywhere non-zero over the scalars of a node's cells, the values its
// particles can take: at the node itself, or else in the table entries the linear lookup reads
// between the smallest and the largest of them. A node whose cells the TF makes all transparent
// is skipped before placement.
PBVR_SHARED bool cells_have_opacity(NodeRecord n) {
  if (tf_lookup(n.scalar).w > pbvr_real(0.0)) return true;
  pbvr_real lo = n.scalar, hi = n.scalar;
  for (uint j = 0u; j < n.corner_count; ++j) {
    CellRecord cell = cell_at(corner_at(n.corner_begin + j).cell_corner >> 3u);
    int count = nodes_per_type(int(cell.type));
    for (int k = 0; k < count; ++k) {
      pbvr_real s = node_point(connectivity_at(cell.first + uint(k))).w;
      lo = min(lo, s);
      hi = max(hi, s);
    }
  }
  pbvr_real last = pbvr_real(params.table_size - 1u);
  uint first = uint(floor(table_coordinate(lo) * last));
  uint end = min(uint(ceil(table_coordinate(hi) * last)), params.table_size - 1u);
  for (uint i = first; i <= end; ++i) {
    if (table_entry(i).w > pbvr_real(0.0)) return true;
  }
  return false;
}

// The packed colour of a node particle of scalar s: the TF's colour, shaded by the node's normal
// when shading is on.
PBVR_SHARED uint node_payload(pbvr_real s, pbvr_vec3 normal) {
  pbvr_vec3 color = pbvr_vec3(tf_lookup(s));
  if (params.shading != 0u) color = shade(color, normal, pbvr_vec3(params.forward));
  return pack_color(color);
}

// The radius of a particle of opacity alpha in a node's share, by the dimension of the node's
// cells (docs/method.md §5). Rods: the radius drops out of the density, so it is the user's, and
// the TF opacity becomes the probability that the node's particle is drawn.
PBVR_SHARED pbvr_real node_particle_radius(NodeRecord n, pbvr_real alpha) {
  if (n.dimension == 3u) return node_radius(alpha, pbvr_real(1.0) / n.measure, params.dt);
  if (n.dimension == 2u) return slab_radius(alpha, n.measure, params.dt);
  return params.line_radius;
}

PBVR_SHARED NodeParticleSize node_particle_size(NodeRecord n) {
  NodeParticleSize z;
  z.alpha = pbvr_real(0.0);
  z.radius = pbvr_real(0.0);
  z.status = kNoParticle;
  if (n.dimension == 0u) return z;
  if (params.node_tf_at_particle != 0u) {
    z.status = cells_have_opacity(n) ? kParticleDrawn : kAlphaZero;
    return z;
  }
  z.alpha = clamp_alpha(tf_lookup(n.scalar).w);
  if (!(z.alpha > pbvr_real(0.0))) {
    z.status = kAlphaZero;
    return z;
  }
  z.radius = node_particle_radius(n, z.alpha);
  z.status = kParticleDrawn;
  return z;
}

// The particle of a node of size z in one repetition; `key` names the node's random stream (its
// index, or its global id in a distributed run).
PBVR_SHARED NodeParticle place_node_particle(NodeRecord n, NodeParticleSize z, uint key, uint repetition) {
  NodeParticle p;
  p.center = pbvr_vec3(pbvr_real(0.0), pbvr_real(0.0), pbvr_real(0.0));
  p.radius = z.radius;
  p.scalar = n.scalar;
  p.status = z.status;
  if (z.status != kParticleDrawn) return p;
  bool at_particle = params.node_tf_at_particle != 0u;
  uint stream = random_stream(key, repetition, params.seed);
  if (!at_particle && n.dimension == 1u && uniform_open(random_draw(stream, 5u)) >= z.alpha) {
    p.status = kRodNotDrawn;
    return p;
  }
  // The node's share of one of its cells: a uniform entry of its alias table, kept with the
  // entry's probability (the fraction of the same draw), else its alias.
  pbvr_real pick = uniform_open(random_draw(stream, 0u)) * pbvr_real(n.corner_count);
  uint j = min(uint(pick), n.corner_count - 1u);
  CornerRecord entry = corner_at(n.corner_begin + j);
  uint cell_corner = pick - pbvr_real(j) >= entry.probability ? entry.alias_cell_corner : entry.cell_corner;
  CellRecord cell = cell_at(cell_corner >> 3u);
  pbvr_vec3 pc = corner_sample(int(cell.type), int(cell_corner & 7u), uniform_open(random_draw(stream, 1u)),
                               uniform_open(random_draw(stream, 2u)), uniform_open(random_draw(stream, 3u)),
                               uniform_open(random_draw(stream, 4u)));
  pbvr_vec4 point = cell_point(cell, pc);
  p.center = pbvr_vec3(point.x, point.y, point.z);
  if (at_particle) {
    // The TF at the particle's own scalar: opacity, radius (with the node's density) and colour.
    p.scalar = point.w;
    pbvr_real alpha = clamp_alpha(tf_lookup(point.w).w);
    if (!(point.w == point.w)) {
      p.status = kNoParticle;  // a NaN among the cell's scalars
      return p;
    }
    if (!(alpha > pbvr_real(0.0))) {
      p.status = kAlphaZero;
      return p;
    }
    if (n.dimension == 1u && uniform_open(random_draw(stream, 5u)) >= alpha) {
      p.status = kRodNotDrawn;
      return p;
    }
    p.radius = node_particle_radius(n, alpha);
  }
  if (n.dimension == 1u && params.line_radius <= pbvr_real(0.0)) {
    // Rod radius given in pixels: the footprint at the particle's depth.
    pbvr_real z_view = dot(p.center - pbvr_vec3(params.eye), pbvr_vec3(params.forward));
    pbvr_real scale = view_half_height(params.orthographic != 0u, params.half_height, params.tan_half_fovy,
                                       max(z_view, params.near_depth));
    p.radius = params.line_radius_px * pixel_size(scale, pbvr_real(params.height));
  }
  return p;
}
