#include "codegen/trig_source.hpp"

namespace chessarm::arm::codegen {

// The sin/cos used by generated code: Cody & Waite's argument reduction by pi/2 in three parts
// (W. J. Cody, W. Waite, "Software Manual for the Elementary Functions", 1980, ch. 8; the parts
// have 33 significant bits, so k * part is exact for |k| < 2^20) and minimax polynomials on
// [-pi/4, pi/4]: sin r = r + r^3 S(r^2) with S of degree 5 and cos r = 1 - r^2/2 + r^4 C(r^2)
// with C of degree 5, the coefficients of fdlibm's __kernel_sin and __kernel_cos (Sun
// Microsystems, 1993; their stated bounds on [-pi/4, pi/4]: |sin r / r - (1 + r^2 S)| <= 2^-58,
// |cos r - (1 - r^2/2 + r^4 C)| <= 2^-58), one term fewer in each than the Taylor series to the
// same accuracy. The polynomials are evaluated by Estrin's scheme (Knuth, TAOCP vol. 2, 4.6.4)
// for a short dependency chain. Measured against std::sin/std::cos: within 3 ulp of glibc's
// result for |x| < 1e5 (tests/arm/dynamics_codegen_more_test.cpp). The quadrant k comes from
// the low mantissa bits of x * 2/pi + 1.5 * 2^52 (= k mod 2^51), with no double -> integer
// conversion and no branch, so the same template runs on doubles and on SIMD vectors.
// Arguments with |x| >= 1e5 (or NaN) go to libm.
const char* const kSincosHelper = R"(namespace {

template <class V, class U>  // V: double or a vector of doubles, U: the same-size uint64 vector
inline void sincos_reduced(const V& x, V* s, V* c) noexcept {
  const V t = x * 0.6366197723675814 + 6755399441055744.0;  // + 1.5 * 2^52: round to integer
  const V k = t - 6755399441055744.0;
  const V r = ((x - k * 1.5707963267341256) - k * 6.077100506303966e-11) -
              k * 2.0222662487959506e-21;
  const V z = r * r;
  const V z2 = z * z;
  const V z4 = z2 * z2;
  const V ps = ((-1.66666666666666324348e-01 + 8.33333333332248946124e-03 * z) +
                z2 * (-1.98412698298579493134e-04 + 2.75573137070700676789e-06 * z)) +
               z4 * (-2.50507602534068634195e-08 + 1.58969099521155010221e-10 * z);
  const V pc = ((4.16666666666666019037e-02 - 1.38888888888741095749e-03 * z) +
                z2 * (2.48015872894767294178e-05 - 2.75573143513906633035e-07 * z)) +
               z4 * (2.08757232129817482790e-09 - 1.13596475577881948265e-11 * z);
  const V sp = r + (r * z) * ps;
  const V cp = (1.0 - 0.5 * z) + z2 * pc;
  // Quadrant k mod 4: swap sin/cos for odd k, then flip the sign bits: sin negative for
  // k = 2, 3; cos negative for k = 1, 2.
  const U ki = std::bit_cast<U>(t);
  const U swap = 0 - (ki & 1);
  const U bs = std::bit_cast<U>(sp);
  const U bc = std::bit_cast<U>(cp);
  *s = std::bit_cast<V>(((bc & swap) | (bs & ~swap)) ^ ((ki & 2) << 62));
  *c = std::bit_cast<V>(((bs & swap) | (bc & ~swap)) ^ (((ki + 1) & 2) << 62));
}

// The same reduction and polynomials for the x86-64-v3/-v4 batch kernels, evaluated by
// Horner's rule and cos r as 1 + z (-1/2 + z C(z)): one multiply fewer per angle (no z^2, z^4)
// and fewer values live at once in a kernel that is bound by its multiplies and registers,
// not by one angle's latency (the scalar functions are, so they keep Estrin's scheme). Lane
// results agree with sincos_reduced's to rounding.
template <class V, class U>
inline void sincos_lanes(const V& x, V* s, V* c) noexcept {
  const V t = x * 0.6366197723675814 + 6755399441055744.0;
  const V k = t - 6755399441055744.0;
  const V r = ((x - k * 1.5707963267341256) - k * 6.077100506303966e-11) -
              k * 2.0222662487959506e-21;
  const V z = r * r;
  const V ps =
      -1.66666666666666324348e-01 +
      z * (8.33333333332248946124e-03 +
           z * (-1.98412698298579493134e-04 +
                z * (2.75573137070700676789e-06 +
                     z * (-2.50507602534068634195e-08 + 1.58969099521155010221e-10 * z))));
  const V pc =
      4.16666666666666019037e-02 +
      z * (-1.38888888888741095749e-03 +
           z * (2.48015872894767294178e-05 +
                z * (-2.75573143513906633035e-07 +
                     z * (2.08757232129817482790e-09 - 1.13596475577881948265e-11 * z))));
  const V sp = r + (r * z) * ps;
  const V cp = 1.0 + z * (-0.5 + z * pc);
  const U ki = std::bit_cast<U>(t);
  const U swap = 0 - (ki & 1);
  const U bs = std::bit_cast<U>(sp);
  const U bc = std::bit_cast<U>(cp);
  *s = std::bit_cast<V>(((bc & swap) | (bs & ~swap)) ^ ((ki & 2) << 62));
  *c = std::bit_cast<V>(((bs & swap) | (bc & ~swap)) ^ (((ki + 1) & 2) << 62));
}

inline void fused_sincos(double x, double* s, double* c) noexcept {
  if (!(std::fabs(x) < 1.0e5)) {
    *s = std::sin(x);
    *c = std::cos(x);
    return;
  }
  sincos_reduced<double, std::uint64_t>(x, s, c);
}

// All sin/cos of the joint angles at once, four angles per 256-bit SIMD vector (GCC/Clang
// vector extensions: one AVX2 register in the x86-64-v3 clone, two SSE2 or NEON registers
// elsewhere). Lane by lane the same operations as fused_sincos, so both give identical results.
template <int kQuads>
inline void batch_sincos(const double* x, double* s, double* c) noexcept {
  bool fast = true;
  for (int i = 0; i < 4 * kQuads; ++i) fast = fast & (std::fabs(x[i]) < 1.0e5);
#if defined(__GNUC__)
  if (fast) {
    typedef double v4d __attribute__((vector_size(32)));
    typedef std::uint64_t v4u __attribute__((vector_size(32)));
    for (int p = 0; p < kQuads; ++p) {
      v4d xv, sv, cv;
      std::memcpy(&xv, x + 4 * p, sizeof xv);
      sincos_reduced<v4d, v4u>(xv, &sv, &cv);
      std::memcpy(s + 4 * p, &sv, sizeof sv);
      std::memcpy(c + 4 * p, &cv, sizeof cv);
    }
    return;
  }
#endif
  (void)fast;
  for (int i = 0; i < 4 * kQuads; ++i) fused_sincos(x[i], &s[i], &c[i]);
}

}  // namespace

)";

}  // namespace chessarm::arm::codegen
