// Counting heap allocations per thread: the proof that the control thread never allocates.
// allocation_counter.cpp interposes glibc's malloc family (malloc, calloc, realloc, memalign,
// aligned_alloc, posix_memalign, valloc, pvalloc) and counts every call on the calling thread, so
// C++ operator new, Eigen, MuJoCo, LCM and libc allocations are all seen. Under AddressSanitizer or
// ThreadSanitizer, which own the malloc family, it counts through the sanitizer's allocation hook
// instead. Compile it into an executable (quadctl, the C++ tests) to enable it; it is not part of
// any library.
#pragma once

namespace quadctl {

// Heap allocations (malloc-family calls) made by the calling thread so far.
long thread_allocations();

}  // namespace quadctl
