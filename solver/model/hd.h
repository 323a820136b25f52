// BPMCAL_HD marks a function that both the CPU backend and CUDA kernels compile.
// Model laws (contact, bond, aerogel normal law) are written once, as BPMCAL_HD inline
// functions over small structs, and never re-derived for a backend (architecture.md §1).
#pragma once

#if defined(__CUDACC__)
#define BPMCAL_HD __host__ __device__
#define BPMCAL_INLINE __forceinline__
#else
#define BPMCAL_HD
#define BPMCAL_INLINE inline
#endif
