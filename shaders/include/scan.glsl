// An exclusive prefix sum over one workgroup of PBVR_SCAN_SIZE values (Hillis and Steele's
// doubling in shared memory). Returns this thread's exclusive prefix; `total` gets the sum.
#ifndef PBVR_SCAN_GLSL
#define PBVR_SCAN_GLSL

shared uint scan_values[PBVR_SCAN_SIZE];

uint workgroup_exclusive_scan(uint value, out uint total) {
  uint i = gl_LocalInvocationID.x;
  scan_values[i] = value;
  barrier();
  for (uint offset = 1u; offset < uint(PBVR_SCAN_SIZE); offset <<= 1u) {
    uint add = i >= offset ? scan_values[i - offset] : 0u;
    barrier();
    scan_values[i] += add;
    barrier();
  }
  total = scan_values[PBVR_SCAN_SIZE - 1];
  return scan_values[i] - value;
}

#endif
