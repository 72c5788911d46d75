/// \file counting_malloc.hpp
/// A counting interposer of malloc/calloc/realloc for the no-allocation tests: include it in
/// exactly one translation unit of a test executable (glibc lets the executable override them).
/// While `runsim::testing::g_counting` is true every call increments `g_allocs`, whoever makes
/// it: Eigen, the standard library, MuJoCo.
#pragma once

#include <atomic>
#include <cstddef>

extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

namespace runsim::testing {
inline std::atomic<bool> g_counting{false};
inline std::atomic<long> g_allocs{0};
}  // namespace runsim::testing

extern "C" void* malloc(std::size_t n) {
  if (runsim::testing::g_counting.load(std::memory_order_relaxed)) runsim::testing::g_allocs.fetch_add(1);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t a, std::size_t b) {
  if (runsim::testing::g_counting.load(std::memory_order_relaxed)) runsim::testing::g_allocs.fetch_add(1);
  return __libc_calloc(a, b);
}
extern "C" void* realloc(void* p, std::size_t n) {
  if (runsim::testing::g_counting.load(std::memory_order_relaxed)) runsim::testing::g_allocs.fetch_add(1);
  return __libc_realloc(p, n);
}
