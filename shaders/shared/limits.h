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

#endif
