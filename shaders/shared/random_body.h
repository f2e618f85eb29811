// Counter-based random numbers shared by C++ and GLSL (see method_body.h for the conventions):
// every draw is a pure function of (key, repetition, seed, draw index), so a render is
// reproducible bit for bit and nothing random is stored between repetitions. No include guard.

// Chris Wellons' lowbias32 integer hash (bias 0.17, "Prospecting for hash functions", 2018).
PBVR_SHARED uint hash_u32(uint x) {
  x ^= x >> 16u;
  x *= 0x7feb352du;
  x ^= x >> 15u;
  x *= 0x846ca68bu;
  x ^= x >> 16u;
  return x;
}

// The random stream of one item (node, cell, ...) in one repetition: two rounds of the hash over
// the item and (repetition, seed) combined by a multiply that keeps repetitions apart.
PBVR_SHARED uint random_stream(uint key, uint repetition, uint seed) {
  return hash_u32(key ^ hash_u32(repetition * 0x9e3779b9u + seed));
}

// Draw k of a stream.
PBVR_SHARED uint random_draw(uint stream, uint k) { return hash_u32(stream + k * 0x9e3779b9u); }

// Uniform in the open interval (0, 1), 24 bits: exact in float and double alike.
PBVR_SHARED pbvr_real uniform_open(uint h) { return (pbvr_real(h >> 8u) + pbvr_real(0.5)) * pbvr_real(1.0 / 16777216.0); }
