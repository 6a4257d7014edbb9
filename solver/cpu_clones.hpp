#pragma once
// The processors the vectorized kernels are compiled for, one chosen when the process starts (GCC's
// function multiversioning): AVX-512 (x86-64-v4), AVX2, and baseline x86-64 (SSE2). The project is
// compiled with -ffp-contract=off (CMakeLists.txt), so no clone fuses a multiply and an add: a run
// gives the same bits whichever clone it lands on.
#define DATI_CPU_CLONES [[gnu::target_clones("arch=x86-64-v4", "avx2", "default")]]
