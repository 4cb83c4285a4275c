// Counting heap allocations per thread: the proof that the control thread never allocates.
// allocation_counter.cpp replaces the global operator new/delete (malloc/free underneath) and
// counts every operator new on the calling thread. Compile it into an executable (quadctl, the
// C++ tests) to enable it; it is not part of any library.
#pragma once

namespace quadctl {

// operator new calls made by the calling thread so far.
long thread_allocations();

}  // namespace quadctl
