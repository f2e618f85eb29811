// The transfer-function table on the device, shared by C++ and GLSL: core::TransferTable::lookup
// in float (linear between entries, clamped). Needs `params` and table_entry(i) in scope.
// No include guard.

// Position of scalar s in the table range, in [0, 1].
PBVR_SHARED pbvr_real table_coordinate(pbvr_real s) {
  pbvr_real span = params.table_hi - params.table_lo;
  return span > pbvr_real(0.0) ? clamp((s - params.table_lo) / span, pbvr_real(0.0), pbvr_real(1.0)) : pbvr_real(0.0);
}

PBVR_SHARED pbvr_vec4 table_at(pbvr_real u) {
  pbvr_real last = pbvr_real(params.table_size - 1u);
  pbvr_real t = u * last;
  pbvr_real k = min(floor(t), last - pbvr_real(1.0));
  uint i = uint(k);
  return mix(table_entry(i), table_entry(i + 1u), t - k);
}

PBVR_SHARED pbvr_vec4 tf_lookup(pbvr_real s) { return table_at(table_coordinate(s)); }
