#include "app/allocation_counter.hpp"

#include <cstdlib>
#include <new>

// The replacements below are malloc / aligned_alloc, so free() is their match; GCC 12 cannot see
// that once it inlines a pair and warns (-Wmismatched-new-delete) wrongly.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
thread_local long t_allocations = 0;
void* checked(void* p) {
  if (!p) throw std::bad_alloc();
  return p;
}
std::size_t round_up(std::size_t n, std::size_t a) { return (n + a - 1) / a * a; }
}  // namespace

long quadctl::thread_allocations() { return t_allocations; }

void* operator new(std::size_t n) {
  ++t_allocations;
  return checked(std::malloc(n ? n : 1));
}
void* operator new[](std::size_t n) {
  ++t_allocations;
  return checked(std::malloc(n ? n : 1));
}
void* operator new(std::size_t n, std::align_val_t a) {
  ++t_allocations;
  return checked(std::aligned_alloc(std::size_t(a), round_up(n ? n : 1, std::size_t(a))));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  ++t_allocations;
  return checked(std::aligned_alloc(std::size_t(a), round_up(n ? n : 1, std::size_t(a))));
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
