/*
 * Sine and cosine for the float kernels (trackslip_gen.emit.c)
 * Generator: trackslip_gen 0.1.0 (CasADi 3.8.2)
 * DO NOT EDIT: written by trackslip_gen.emit.
 */
/* Sine and cosine of one argument in single precision, for the float kernels of
 * trackslip_gen.emit.c (included by each kernel file that pairs a sine and a cosine).
 * x = k*pi/2 + r with k the integer nearest to x*2/pi and |r| <= pi/4, then the Cephes
 * minimax polynomials for sin r and cos r, and the quadrant k mod 4 picks and signs
 * them.  For |x| <= TRACKSLIP_SINCOS_RANGE the reduction is Cody-Waite (pi/2 in three
 * parts, exact products), inlined; beyond, out of line, Payne-Hanek (x times 2/pi to 96
 * bits in integer arithmetic).  Within 3 float ulp of the exact values for every finite
 * x (tests/emit/test_emit_sincos.py); NaN for NaN and +-Inf; no libm, no errno.
 * Needs IEEE round-to-nearest arithmetic (no -ffast-math) and casadi_real = float.
 * The constants are trackslip_gen.emit.c's, in trackslip_sincosf_constants.h. */
#ifndef TRACKSLIP_SINCOSF_H
#define TRACKSLIP_SINCOSF_H

#include <math.h>
#include <stdint.h>
#include "trackslip_sincosf_constants.h"

typedef struct {
  casadi_real s;
  casadi_real c;
} trackslip_sincos;

#if defined(__GNUC__)
#define TRACKSLIP_SINCOS_INLINE static inline __attribute__((always_inline))
#define TRACKSLIP_SINCOS_COLD static __attribute__((noinline, cold))
#else
#define TRACKSLIP_SINCOS_INLINE static inline
#define TRACKSLIP_SINCOS_COLD static
#endif

/* sin and cos of quadrant*pi/2 + r, |r| <= pi/4 (quadrant modulo 4). */
TRACKSLIP_SINCOS_INLINE trackslip_sincos trackslip_sincos_reduced(casadi_real r, uint32_t quadrant) {
  const casadi_real z = r * r;
  const casadi_real s = r + ((r * z) * (TRACKSLIP_SINCOS_S0 + (z * (TRACKSLIP_SINCOS_S1 + (z * TRACKSLIP_SINCOS_S2)))));
  const casadi_real c = (TRACKSLIP_SINCOS_ONE - (TRACKSLIP_SINCOS_HALF * z)) + ((z * z) * (TRACKSLIP_SINCOS_C0 + (z * (TRACKSLIP_SINCOS_C1 + (z * TRACKSLIP_SINCOS_C2)))));
  const casadi_real s1 = ((quadrant & 1u) != 0u) ? c : s;
  const casadi_real c1 = ((quadrant & 1u) != 0u) ? s : c;
  trackslip_sincos out;
  out.s = ((quadrant & 2u) != 0u) ? -s1 : s1;
  out.c = (((quadrant + 1u) & 2u) != 0u) ? -c1 : c1;
  return out;
}

/* 32 bits of 2/pi from bit t on.  2/pi = 0.A2F9836E... (hex) after 16 zero bits: bit t
 * of the table (from the most significant bit of word 0) is the bit of weight
 * 2^(15 - t) of 2/pi. */
TRACKSLIP_SINCOS_INLINE uint32_t trackslip_two_over_pi_bits(uint32_t t) {
  static const uint32_t two_over_pi[TRACKSLIP_SINCOS_TABLE_WORDS] = TRACKSLIP_SINCOS_TABLE;
  const uint64_t pair = ((uint64_t)two_over_pi[t >> 5u] << 32u) | (uint64_t)two_over_pi[(t >> 5u) + 1u];
  const uint32_t shift = 32u - (t & 31u);
  return (uint32_t)(pair >> shift);
}

/* |x| > TRACKSLIP_SINCOS_RANGE or not finite: |x| = m 2^e with a 24-bit integer m; the
 * terms of m 2^e 2/pi that are multiples of 4 are skipped, the next 96 bits of 2/pi give
 * k mod 4 and the fraction r/(pi/2) to 61 bits.  The union reads the bits of |x| (MISRA
 * deviation 19.2, generated/misra/). */
TRACKSLIP_SINCOS_COLD trackslip_sincos trackslip_sincosf_large(casadi_real x) {
  union {
    casadi_real f;
    uint32_t u;
  } bits;
  trackslip_sincos out;
  bits.f = fabsf(x);
  if (!(bits.f <= TRACKSLIP_SINCOS_MAX)) {
    out.s = x - x;
    out.c = out.s;
  } else {
    const uint64_t m = (uint64_t)((bits.u & 0x7FFFFFu) | 0x800000u);
    /* |x| > TRACKSLIP_SINCOS_RANGE: the biased exponent is at least TRACKSLIP_SINCOS_BIAS + 3 */
    const uint32_t t = (bits.u >> 23u) - TRACKSLIP_SINCOS_BIAS;
    const uint64_t p2 = m * (uint64_t)trackslip_two_over_pi_bits(t);
    const uint64_t p1 = m * (uint64_t)trackslip_two_over_pi_bits(t + 32u);
    const uint64_t p0 = m * (uint64_t)trackslip_two_over_pi_bits(t + 64u);
    const uint64_t product = (p2 << 32u) + p1 + (p0 >> 32u);
    const uint64_t fraction = product << 2u;
    const uint64_t quadrant = ((product >> 62u) + (fraction >> 63u)) & 3u;
    /* r/(pi/2) in [-1/2, 1/2) times 2^63, fraction read as a two's complement */
    const uint64_t half = fraction >> 1u;
    const uint64_t magnitude = half & 0x3FFFFFFFFFFFFFFFu;
    const uint64_t sign = half & 0x4000000000000000u;
    const int64_t turns = (int64_t)magnitude - (int64_t)sign;
    const casadi_real hi = (casadi_real)turns;
    const int64_t rest = turns - (int64_t)hi;
    const casadi_real lo = (casadi_real)rest;
    const casadi_real r = (hi * TRACKSLIP_SINCOS_SCALE0) + ((hi * TRACKSLIP_SINCOS_SCALE1) + (lo * TRACKSLIP_SINCOS_SCALE0));
    out = trackslip_sincos_reduced(r, (uint32_t)quadrant);
  }
  if (x < TRACKSLIP_SINCOS_ZERO) {
    out.s = -out.s;
  }
  return out;
}

TRACKSLIP_SINCOS_INLINE trackslip_sincos trackslip_sincosf(casadi_real x) {
  trackslip_sincos out;
  if (!(fabsf(x) <= TRACKSLIP_SINCOS_RANGE)) {
    out = trackslip_sincosf_large(x);
  } else {
    const casadi_real k = ((x * TRACKSLIP_SINCOS_TWO_OVER_PI) + TRACKSLIP_SINCOS_ROUND) - TRACKSLIP_SINCOS_ROUND;
    const casadi_real r = ((x - (k * TRACKSLIP_SINCOS_PI_2_0)) - (k * TRACKSLIP_SINCOS_PI_2_1)) - (k * TRACKSLIP_SINCOS_PI_2_2);
    /* k is an integer of magnitude < 2^12: its low bits as unsigned */
    out = trackslip_sincos_reduced(r, (uint32_t)(int32_t)k);
  }
  return out;
}

#endif /* TRACKSLIP_SINCOSF_H */
