#include "app/allocation_counter.hpp"

#include <cerrno>
#include <cstddef>

namespace {
// Plain integer, initial-exec TLS of the executable: reading it never allocates.
thread_local long t_allocations = 0;
}  // namespace

long quadctl::thread_allocations() { return t_allocations; }

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
// AddressSanitizer and ThreadSanitizer replace the malloc family themselves (their allocator keeps
// the shadow state), so the glibc interposition below would clash with theirs. Their allocator
// calls __sanitizer_malloc_hook (a weak symbol of the sanitizer runtime, defined here) on the
// allocating thread for every heap allocation it serves, C and C++ alike: the same count.
extern "C" void __sanitizer_malloc_hook(const volatile void*, std::size_t) { ++t_allocations; }
#else
// Every heap allocation of the process goes through glibc's malloc family; defining these symbols
// in the executable interposes them for every library it loads (libstdc++'s operator new, Eigen,
// MuJoCo, LCM, yaml-cpp, libc itself), so the count below sees C and C++ allocations alike. Each
// replacement counts on the calling thread and forwards to glibc's own implementation.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void __libc_free(void*);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
}

extern "C" {
void* malloc(std::size_t n) {
  ++t_allocations;
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t size) {
  ++t_allocations;
  return __libc_calloc(n, size);
}
void* realloc(void* p, std::size_t n) {
  ++t_allocations;
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t n) {
  ++t_allocations;
  return __libc_memalign(alignment, n);
}
void* aligned_alloc(std::size_t alignment, std::size_t n) {
  ++t_allocations;
  return __libc_memalign(alignment, n);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  if (alignment % sizeof(void*) != 0 || (alignment & (alignment - 1)) != 0) return EINVAL;
  ++t_allocations;
  void* p = __libc_memalign(alignment, n);
  if (!p && n) return ENOMEM;
  *out = p;
  return 0;
}
void* valloc(std::size_t n) {
  ++t_allocations;
  return __libc_valloc(n);
}
void* pvalloc(std::size_t n) {
  ++t_allocations;
  return __libc_pvalloc(n);
}
}
#endif
