// Shared by the radar kernels (row_filter.cpp, local_map_kernel.cpp): each kernel is built twice,
// for AVX2 and for baseline x86-64, from one body, and a call takes the AVX2 build when the CPU has
// AVX2 (kernel::Avx2Flag(); tests switch it off to compare the builds). FMA is never enabled and
// the kernels keep each expression's order, so no build contracts a multiply-add or reassociates
// a sum: both builds give the same bits. The GNU vector types do element-wise IEEE operations
// (split into halves where a build lacks the width).
//
// THREEDRO_RADAR_KERNEL(ret, Name, (params), (args)) { body } defines `ret Name(params)`.
#pragma once

#include <atomic>
#include <cstdint>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define THREEDRO_RADAR_KERNEL(ret, name, params, args)                                     \
  static inline __attribute__((always_inline)) ret name##Body params;                      \
  __attribute__((target("avx2"))) static ret name##Avx2 params { return name##Body args; } \
  static ret name##Baseline params { return name##Body args; }                             \
  ret name params {                                                                        \
    return ::threedro::core::kernel::UseAvx2() ? name##Avx2 args : name##Baseline args;    \
  }                                                                                        \
  static inline __attribute__((always_inline)) ret name##Body params
#define THREEDRO_RADAR_KERNEL_DISPATCH 1
#else
#define THREEDRO_RADAR_KERNEL(ret, name, params, args) ret name params
#endif

namespace threedro::core::kernel {

// Whether the kernels (these and the factors' pixel kernels) take their AVX2 builds: the CPU has
// AVX2, unless a test switched them off (both builds must give the same bits). Always false
// without the two builds.
inline std::atomic<bool>& Avx2Flag() {
  static std::atomic<bool> flag([] {
#ifdef THREEDRO_RADAR_KERNEL_DISPATCH
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
#else
    return false;
#endif
  }());
  return flag;
}
inline bool UseAvx2() { return Avx2Flag().load(std::memory_order_relaxed); }

typedef float V8f __attribute__((vector_size(32)));
typedef float V4f __attribute__((vector_size(16)));
typedef double V4d __attribute__((vector_size(32)));
typedef double V2d __attribute__((vector_size(16)));
typedef long long V4l __attribute__((vector_size(32)));
typedef int V4i __attribute__((vector_size(16)));
typedef int V8i __attribute__((vector_size(32)));
typedef std::uint32_t V8u __attribute__((vector_size(32)));

}  // namespace threedro::core::kernel
