/* -*- c++ -*- ----------------------------------------------------------
   lmpgel: bond_style gel plugin for LAMMPS.

   The SIMD layer of the bond kernel: vectors of W doubles (GCC/Clang
   vector extensions) and the few lane-wise primitives the kernel
   (bond_gel_kernel.inc) uses, for SSE2 (W = 2, the x86-64 baseline, or
   generic vectors elsewhere) in namespace simd2 and, on x86-64 with GCC,
   AVX (W = 4) in namespace simd4:
     bc(a)   broadcast, vsqrt, movemask, lt, le, ne (lane masks as vd bit
             patterns), mand, mor, mandnot (~m & a)
     gather(p, idx)   vd of p[idx[L]]; gather<S>(p, idx): p[S idx[L]]
   Included by bond_gel.cpp only, inside its anonymous namespace, after
   <immintrin.h> (x86-64).
------------------------------------------------------------------------- */

#ifndef LMPGEL_GEL_SIMD_H
#define LMPGEL_GEL_SIMD_H

namespace simd2 {
constexpr int W = 2;
typedef double vd __attribute__((vector_size(16)));
typedef long long vm __attribute__((vector_size(16)));

static inline vd bc(double a)
{
  return vd{a, a};
}
template <class I> static inline vd gather(const double *p, const I *idx)
{
  return vd{p[idx[0]], p[idx[1]]};
}
// p[S idx[L]] (array offsets from indices)
template <long S> static inline vd gather(const double *p, const int *idx)
{
  return vd{p[S * idx[0]], p[S * idx[1]]};
}
#if defined(__SSE2__)
static inline int movemask(vd m)
{
  return _mm_movemask_pd((__m128d) m);
}
static inline vd vsqrt(vd a)
{
  return (vd) _mm_sqrt_pd((__m128d) a);
}
static inline vd lt(vd a, vd b)
{
  return (vd) _mm_cmplt_pd((__m128d) a, (__m128d) b);
}
static inline vd le(vd a, vd b)
{
  return (vd) _mm_cmple_pd((__m128d) a, (__m128d) b);
}
static inline vd ne(vd a, vd b)
{
  return (vd) _mm_cmpneq_pd((__m128d) a, (__m128d) b);
}
static inline vd mand(vd m, vd a)
{
  return (vd) _mm_and_pd((__m128d) m, (__m128d) a);
}
static inline vd mor(vd m, vd a)
{
  return (vd) _mm_or_pd((__m128d) m, (__m128d) a);
}
static inline vd mandnot(vd m, vd a)    // ~m & a
{
  return (vd) _mm_andnot_pd((__m128d) m, (__m128d) a);
}
#else
static inline int movemask(vd m)
{
  const vm b = (vm) m;
  return (b[0] ? 1 : 0) | (b[1] ? 2 : 0);
}
static inline vd vsqrt(vd a)
{
  return vd{sqrt(a[0]), sqrt(a[1])};
}
static inline vd lt(vd a, vd b)
{
  return (vd) (vm) (a < b);
}
static inline vd le(vd a, vd b)
{
  return (vd) (vm) (a <= b);
}
static inline vd ne(vd a, vd b)
{
  return (vd) (vm) (a != b);
}
static inline vd mand(vd m, vd a)
{
  return (vd) ((vm) m & (vm) a);
}
static inline vd mor(vd m, vd a)
{
  return (vd) ((vm) m | (vm) a);
}
static inline vd mandnot(vd m, vd a)
{
  return (vd) (~(vm) m & (vm) a);
}
#endif
}    // namespace simd2



#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(LMPGEL_NO_AVX)
#define LMPGEL_AVX 1
#pragma GCC push_options
#pragma GCC target("avx")
namespace simd4 {
constexpr int W = 4;
typedef double vd __attribute__((vector_size(32)));

static inline vd bc(double a)
{
  return vd{a, a, a, a};
}
template <class I> static inline vd gather(const double *p, const I *idx)
{
  return vd{p[idx[0]], p[idx[1]], p[idx[2]], p[idx[3]]};
}
// p[S idx[L]] (array offsets from indices)
template <long S> static inline vd gather(const double *p, const int *idx)
{
  return vd{p[S * idx[0]], p[S * idx[1]], p[S * idx[2]], p[S * idx[3]]};
}
static inline int movemask(vd m)
{
  return _mm256_movemask_pd((__m256d) m);
}
static inline vd vsqrt(vd a)
{
  return (vd) _mm256_sqrt_pd((__m256d) a);
}
static inline vd lt(vd a, vd b)
{
  return (vd) _mm256_cmp_pd((__m256d) a, (__m256d) b, _CMP_LT_OQ);
}
static inline vd le(vd a, vd b)
{
  return (vd) _mm256_cmp_pd((__m256d) a, (__m256d) b, _CMP_LE_OQ);
}
static inline vd ne(vd a, vd b)
{
  return (vd) _mm256_cmp_pd((__m256d) a, (__m256d) b, _CMP_NEQ_UQ);
}
static inline vd mand(vd m, vd a)
{
  return (vd) _mm256_and_pd((__m256d) m, (__m256d) a);
}
static inline vd mor(vd m, vd a)
{
  return (vd) _mm256_or_pd((__m256d) m, (__m256d) a);
}
static inline vd mandnot(vd m, vd a)    // ~m & a
{
  return (vd) _mm256_andnot_pd((__m256d) m, (__m256d) a);
}
}    // namespace simd4
#pragma GCC pop_options
#endif

#endif
