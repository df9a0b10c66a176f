// Shared by the radar kernels (row_filter.cpp, local_map_kernel.cpp): each kernel is built twice,
// for AVX2 and for baseline x86-64, and the build is picked at load time (GNU ifunc). FMA is never
// enabled and the kernels keep each expression's order, so no build contracts a multiply-add or
// reassociates a sum: both builds give the same bits. The GNU vector types do element-wise IEEE
// operations (split into halves where a build lacks the width).
#pragma once

#include <cstdint>

#if defined(__x86_64__) && defined(__linux__) && (defined(__GNUC__) || defined(__clang__))
#define THREEDRO_KERNEL_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define THREEDRO_KERNEL_CLONES
#endif

namespace threedro::core::kernel {

typedef float V8f __attribute__((vector_size(32)));
typedef float V4f __attribute__((vector_size(16)));
typedef double V4d __attribute__((vector_size(32)));
typedef double V2d __attribute__((vector_size(16)));
typedef long long V4l __attribute__((vector_size(32)));
typedef int V4i __attribute__((vector_size(16)));
typedef std::uint32_t V8u __attribute__((vector_size(32)));

}  // namespace threedro::core::kernel
