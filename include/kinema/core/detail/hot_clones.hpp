#pragma once
/// @file
/// Internal: KINEMA_HOT_CLONES marks a hot function to be compiled twice, for the portable
/// baseline (x86-64-v2) and for x86-64-v3 (AVX2 + FMA), chosen once at load time by the processor
/// (GCC's function multi-versioning, an ifunc), so a portable build still uses fused multiply-adds
/// where the CPU has them (about 20 % on forward kinematics here). GCC only, and not under the
/// sanitizers or when the whole build already targets AVX2. Not part of the public API.

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && \
    !defined(__SANITIZE_ADDRESS__) && !defined(__AVX2__)
#define KINEMA_HOT_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define KINEMA_HOT_CLONES
#endif
