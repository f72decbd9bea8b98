// DIVELAB_TARGET_CLONES: compile a hot loop for AVX-512, AVX2 and plain
// x86-64, the loader picking one for the CPU (an ifunc), because Debian builds
// for plain x86-64 and these loops are where the vector width pays. The
// micro-architecture levels, not the bare "avx2" or "avx512f": those leave out
// the fused multiply-add on 256-bit vectors, which every CPU with them has. Used by the
// custom DNN layers (depthwise_layer.cc, pointwise_layer.cc); internal.
#pragma once

// Under ThreadSanitizer the loader would run the instrumented picker before
// the sanitizer's runtime exists, and crash: that build keeps the plain
// version only.
#if defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define DIVELAB_NO_TARGET_CLONES
#endif
#endif
#if defined(__SANITIZE_THREAD__)
#define DIVELAB_NO_TARGET_CLONES
#endif
#ifdef DIVELAB_NO_TARGET_CLONES
#define DIVELAB_TARGET_CLONES
#else
#define DIVELAB_TARGET_CLONES \
  __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
