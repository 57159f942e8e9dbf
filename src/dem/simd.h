#pragma once
// Function multi-versioning for the hot loops: PEBBLEDEM_SIMD_CLONES builds a function for AVX-512
// (x86-64-v4), AVX2 (x86-64-v3) and the baseline, and picks one at load time for the CPU at hand,
// so that a default (portable) build vectorises the contact kernels on the machine it runs on.
// Results do not depend on the version chosen: the project compiles with -ffp-contract=off (no
// fused multiply-adds) and the kernels use only +, -, *, / and sqrt, which are correctly rounded
// in scalar and vector code alike.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && !defined(PEBBLEDEM_NO_CLONES)
#define PEBBLEDEM_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define PEBBLEDEM_SIMD_CLONES
#endif
// For a kernel body shared by several cloned functions: inlined into each clone, so that each is
// compiled (and vectorised) for its own instruction set.
#if defined(__GNUC__)
#define PEBBLEDEM_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define PEBBLEDEM_ALWAYS_INLINE inline
#endif
// Hides a loop counter from the vectoriser. For short loops whose order of additions must stay
// fixed (the per-pebble sums), GCC's 2-wide vector version keeps the order by splitting each
// vector back into lanes, through the stack, and costs more than the scalar loop it replaces.
#if defined(__GNUC__)
#define PEBBLEDEM_NOT_VECTORISED(counter) __asm__("" : "+r"(counter))
#else
#define PEBBLEDEM_NOT_VECTORISED(counter) (void)0
#endif
