// Limits shared by C++ and GLSL (the common subset: #define constants only).
#ifndef PBVR_SHADERS_SHARED_LIMITS_H
#define PBVR_SHADERS_SHARED_LIMITS_H

// Threads per compute workgroup for 1-D passes.
#define PBVR_WORKGROUP_SIZE 64

// Threads per workgroup of the prefix-sum passes: cells are counted and scanned in blocks of this
// many, and the block totals by one workgroup.
#define PBVR_SCAN_SIZE 256

#endif
