// Transparent huge pages for the programs' own allocations: glibc's malloc advises them for its
// large chunks when started with the tunable glibc.malloc.hugetlb=1 (read once, at start-up).
// A large mesh touches millions of fresh 4 KiB pages, and in a virtual machine each fault costs
// microseconds: on the 2-core VM of docs/scale.md a 279 MB .vtu read in 1.24 s instead of 0.43 s
// and the node setup of 6M tetrahedra took 2.6 s instead of 1.9 s without them.
#pragma once

namespace pbvr::cli {

// Re-executes the program once with the tunable, unless GLIBC_TUNABLES is set already,
// PBVR_HUGE_PAGES=0, or the kernel never gives huge pages. Returns (and changes nothing) when the
// re-execution fails. Call first thing in main, before any thread starts.
void prefer_huge_pages(char** argv);

}  // namespace pbvr::cli
