#pragma once
/// \file
/// The inner loop of GaussianRbf (rbf_network.hpp): the Gaussian hidden layer
/// h_j = exp(−‖x̃ − c_j‖²/(2 b_j²)) of a normalised input and, fused with it, the output
/// accumulation Wᵀ H, several centres at a time (docs/theory/slider-pkm.md §7, (22)–(23)).
///
/// **Why a kernel of its own.** At the compensator's size (9 inputs, 200 centres, 3 outputs) the
/// work is ≈ 2 400 multiply–adds and 200 exponentials; one call of the C library's scalar `exp`
/// costs about as much as 20 multiply–adds, so the exponentials dominated. Here the exponential
/// is evaluated lane-parallel with the same arithmetic as the distances: a round-to-nearest
/// range reduction x = k ln 2 + r, |r| ≤ ln 2 / 2 (Cody–Waite two-part ln 2, exact for
/// |k| < 2²¹), the degree-13 Taylor polynomial of e^r by Estrin's scheme (truncation error
/// < 4e-18 relative; the result is within a few ulp of the correctly rounded value, checked
/// against std::exp in tests/unit/test_rbf_network.cpp), and 2^k built in the exponent bits.
/// Arguments below −708 (h < 3.3e-308, where e^x would leave the normal range) give 0: such a
/// unit contributes nothing an output can resolve. A NaN stays NaN.
///
/// **Instruction sets.** The code uses GCC/Clang vector extensions and is compiled up to three
/// times: for the translation unit's own target with 4 lanes (x86-64's baseline: SSE2), and on
/// x86-64 with `target("avx2,fma")` (4 lanes) and with `target("avx512f,avx512dq")` (8 lanes,
/// one register), the best chosen at run time from what the processor reports
/// (`__builtin_cpu_supports`, read once). The library asks for no compiler flag and leaks none
/// into a user's build. The variants differ in the rounding of fused multiply–adds and in the
/// order of the final sums (round-off), so results are bit-identical from run to run on one
/// machine and agree to round-off between machines. Other compilers get a scalar loop with
/// `std::exp`. The kernel never allocates and never throws.

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstring>

namespace daectl::approximation::detail {

/// Pointers into a network's parameters, all column-major with the centres along the rows:
/// `centres` (m × n, leading dimension m), `weights` ((m + 1) × p, leading dimension m + 1, row
/// m = the bias row), and m-vectors ‖c_j‖² and −1/(2 b_j²).
struct GaussianLayerView {
  const double* centres = nullptr;
  const double* centre_sq_norm = nullptr;
  const double* neg_half_inv_width_sq = nullptr;
  const double* weights = nullptr;
  Eigen::Index num_centres = 0;  ///< m
};

/// Which compiled form of the kernel runs (see the file documentation).
enum class GaussianKernelIsa { kBaseline, kAvx2Fma, kAvx512 };

#if defined(__GNUC__) || defined(__clang__)

#define DAECTL_GAUSSIAN_KERNEL_VECTORISED 1

using Pack4 = double __attribute__((vector_size(32), aligned(8)));
using Bits4 = long long __attribute__((vector_size(32), aligned(8)));  // comparison results
using Word4 = unsigned long long __attribute__((vector_size(32), aligned(8)));  // bit arithmetic (wraps)
using Pack8 = double __attribute__((vector_size(64), aligned(8)));
using Bits8 = long long __attribute__((vector_size(64), aligned(8)));
using Word8 = unsigned long long __attribute__((vector_size(64), aligned(8)));

template <int Lanes>
struct PackOf;
template <>
struct PackOf<4> {
  using Pack = Pack4;
  using Bits = Bits4;
  using Word = Word4;
};
template <>
struct PackOf<8> {
  using Pack = Pack8;
  using Bits = Bits8;
  using Word = Word8;
};

template <class Pack>
[[gnu::always_inline]] inline void load_pack(const double* p, Pack& v) noexcept {
  std::memcpy(&v, p, sizeof v);
}

// Every helper below takes its vectors by reference and writes its result to one: GCC warns
// (-Wpsabi) about any function that passes a wide vector by value in a translation unit
// compiled without AVX, even when the function is always inlined.

/// e^x lane by lane for x ≤ 0, in place (see the file documentation); x < −708 gives 0, NaN
/// gives NaN.
template <int L>
[[gnu::always_inline]] inline void exp_nonpositive(typename PackOf<L>::Pack& x) noexcept {
  using Pack = typename PackOf<L>::Pack;
  using Word = typename PackOf<L>::Word;
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kLn2Hi = 0x1.62e42fee00000p-1;   // ln 2 to 32 bits: k·kLn2Hi is exact
  constexpr double kLn2Lo = 0x1.a39ef35793c76p-33;  // ln 2 − kLn2Hi
  constexpr double kRoundMagic = 0x1.8p52;          // t + 1.5·2⁵² rounds t to an integer
  constexpr double kUnderflow = -708.0;
  const Pack magic = Pack{} + kRoundMagic;
  const Pack shifted = x * kLog2e + magic;  // k + 1.5·2⁵², k = round(x log₂e)
  const Pack k = shifted - magic;
  const Pack r = (x - k * kLn2Hi) - k * kLn2Lo;  // |r| ≤ ln 2 / 2
  // Σ rⁱ/i!, i = 0…13, by Estrin's scheme: depth 5 instead of Horner's 13, so that the processor
  // overlaps successive packs (the loop is otherwise latency-bound).
  const Pack r2 = r * r;
  const Pack r4 = r2 * r2;
  const Pack r8 = r4 * r4;
  const Pack p01 = r + 1.0;
  const Pack p23 = r * 0.16666666666666666 + 0.5;
  const Pack p45 = r * 0.008333333333333333 + 0.041666666666666664;
  const Pack p67 = r * 0.0001984126984126984 + 0.001388888888888889;
  const Pack p89 = r * 2.7557319223985893e-06 + 2.48015873015873e-05;
  const Pack p1011 = r * 2.505210838544172e-08 + 2.755731922398589e-07;
  const Pack p1213 = r * 1.6059043836821613e-10 + 2.08767569878681e-09;
  const Pack p0_3 = p23 * r2 + p01;
  const Pack p4_7 = p67 * r2 + p45;
  const Pack p8_11 = p1011 * r2 + p89;
  const Pack p0_7 = p4_7 * r4 + p0_3;
  const Pack p8_13 = p1213 * r4 + p8_11;
  const Pack p = p8_13 * r8 + p0_7;
  // 2^k: the low bits of `shifted` hold k; move k + 1023 into the exponent field. (Casts between
  // vector types of one size reinterpret the bits; unsigned arithmetic wraps where a lane that
  // underflows, masked out below, would overflow a signed one.)
  const Word scale_bits = (((Word)shifted - (Word)magic) + 1023u) << 52;
  const Word underflow = (Word)(x < kUnderflow);  // all ones where x < −708 (not for NaN)
  x = (Pack)((Word)(p * (Pack)scale_bits) & ~underflow);
}

/// h_j for the L centres j0 … j0 + L − 1 (every one must exist) into `h`. `m2x` = −2x̃,
/// `xn_sq` = ‖x̃‖².
template <int L, int N>
[[gnu::always_inline]] inline void gaussian_pack(const GaussianLayerView& v, const double* m2x, double xn_sq, Eigen::Index j0,
                                                 typename PackOf<L>::Pack& h) noexcept {
  using Pack = typename PackOf<L>::Pack;
  using Bits = typename PackOf<L>::Bits;
  const Eigen::Index m = v.num_centres;
  // ‖c_j‖² − 2 c_jᵀx̃ + ‖x̃‖² in three interleaved partial sums (a shorter dependency chain).
  Pack s[3] = {{}, {}, {}};
  load_pack(v.centre_sq_norm + j0, s[0]);
  s[2] += xn_sq;
  for (int k = 0; k < N; ++k) {
    Pack c;
    load_pack(v.centres + k * m + j0, c);
    s[k % 3] += c * m2x[k];
  }
  const Pack d = s[0] + (s[1] + s[2]);
  // ‖x̃ − c‖² ≥ 0 up to rounding: clamp at 0 (a NaN stays NaN).
  const Bits negative = (Bits)(d < Pack{});
  Pack nh;
  load_pack(v.neg_half_inv_width_sq + j0, nh);
  h = (Pack)((Bits)d & ~negative) * nh;
  exp_nonpositive<L>(h);
}

/// The last len < L centres from j0 on, copied into zero-padded packs so that they go through
/// exactly the arithmetic of the others; the caller discards the padded lanes.
template <int L, int N>
[[gnu::always_inline]] inline void gaussian_tail(const GaussianLayerView& v, const double* m2x, double xn_sq, Eigen::Index j0,
                                                 Eigen::Index len, typename PackOf<L>::Pack& h) noexcept {
  double centres[N * L] = {};
  double norm[L] = {};
  double nh[L] = {};
  for (Eigen::Index i = 0; i < len; ++i) {
    norm[i] = v.centre_sq_norm[j0 + i];
    nh[i] = v.neg_half_inv_width_sq[j0 + i];
    for (Eigen::Index k = 0; k < N; ++k) centres[k * L + i] = v.centres[k * v.num_centres + j0 + i];
  }
  GaussianLayerView padded;
  padded.centres = centres;
  padded.centre_sq_norm = norm;
  padded.neg_half_inv_width_sq = nh;
  padded.num_centres = L;
  gaussian_pack<L, N>(padded, m2x, xn_sq, 0, h);
}

/// out_i = W(m, i) + Σ_j W(j, i) h_j, i < P.
template <int L, int N, int P>
[[gnu::always_inline]] inline void gaussian_layer_outputs_body(const GaussianLayerView& v, const double* m2x, double xn_sq, double* out) noexcept {
  using Pack = typename PackOf<L>::Pack;
  const Eigen::Index m = v.num_centres;
  const Eigen::Index ldw = m + 1;
  constexpr Eigen::Index kOutputsPerPass = P > 4 ? 4 : P;  // accumulators kept in registers
  for (Eigen::Index i0 = 0; i0 < P; i0 += kOutputsPerPass) {
    const Eigen::Index count = std::min<Eigen::Index>(kOutputsPerPass, P - i0);
    Pack acc[kOutputsPerPass] = {};
    Eigen::Index j0 = 0;
    for (; j0 + L <= m; j0 += L) {
      Pack h;
      gaussian_pack<L, N>(v, m2x, xn_sq, j0, h);
      for (Eigen::Index i = 0; i < count; ++i) {
        Pack w;
        load_pack(v.weights + (i0 + i) * ldw + j0, w);
        acc[i] += w * h;
      }
    }
    const Eigen::Index len = m - j0;
    double tail[L] = {};
    if (len > 0) {
      Pack h;
      gaussian_tail<L, N>(v, m2x, xn_sq, j0, len, h);
      std::memcpy(tail, &h, sizeof tail);
    }
    for (Eigen::Index i = 0; i < count; ++i) {
      const double* w = v.weights + (i0 + i) * ldw;
      double lanes[L];
      std::memcpy(lanes, &acc[i], sizeof lanes);
      double s = 0.0;
      for (const double l : lanes) s += l;
      for (Eigen::Index t = 0; t < len; ++t) s += w[j0 + t] * tail[t];
      out[i0 + i] = w[m] + s;
    }
  }
}

/// h_j for j < m into h[0 … m − 1].
template <int L, int N>
[[gnu::always_inline]] inline void gaussian_layer_hidden_body(const GaussianLayerView& v, const double* m2x, double xn_sq, double* h) noexcept {
  using Pack = typename PackOf<L>::Pack;
  const Eigen::Index m = v.num_centres;
  Eigen::Index j0 = 0;
  for (; j0 + L <= m; j0 += L) {
    Pack e;
    gaussian_pack<L, N>(v, m2x, xn_sq, j0, e);
    std::memcpy(h + j0, &e, sizeof e);
  }
  if (j0 < m) {
    Pack e;
    gaussian_tail<L, N>(v, m2x, xn_sq, j0, m - j0, e);
    double lanes[L];
    std::memcpy(lanes, &e, sizeof lanes);
    for (Eigen::Index i = 0; j0 + i < m; ++i) h[j0 + i] = lanes[i];
  }
}

/// The kernel's entry points, one per instruction set. `m2x` = −2x̃ (N entries), `xn_sq` = ‖x̃‖²,
/// `out` P entries, `h` m entries.
template <int N, int P>
void gaussian_layer_outputs_baseline(const GaussianLayerView& v, const double* m2x, double xn_sq, double* out) noexcept {
  gaussian_layer_outputs_body<4, N, P>(v, m2x, xn_sq, out);
}
template <int N>
void gaussian_layer_hidden_baseline(const GaussianLayerView& v, const double* m2x, double xn_sq,
                                    double* h) noexcept {
  gaussian_layer_hidden_body<4, N>(v, m2x, xn_sq, h);
}

#if defined(__x86_64__)
#define DAECTL_GAUSSIAN_KERNEL_X86_VARIANTS 1
template <int N, int P>
[[gnu::target("avx2,fma")]] void gaussian_layer_outputs_avx2(const GaussianLayerView& v, const double* m2x, double xn_sq, double* out) noexcept {
  gaussian_layer_outputs_body<4, N, P>(v, m2x, xn_sq, out);
}
template <int N>
[[gnu::target("avx2,fma")]] void gaussian_layer_hidden_avx2(const GaussianLayerView& v, const double* m2x, double xn_sq, double* h) noexcept {
  gaussian_layer_hidden_body<4, N>(v, m2x, xn_sq, h);
}
template <int N, int P>
[[gnu::target("avx512f,avx512dq,avx2,fma")]] void gaussian_layer_outputs_avx512(const GaussianLayerView& v, const double* m2x,
                                                                                double xn_sq,
                                                                                double* out) noexcept {
  gaussian_layer_outputs_body<8, N, P>(v, m2x, xn_sq, out);
}
template <int N>
[[gnu::target("avx512f,avx512dq,avx2,fma")]] void gaussian_layer_hidden_avx512(const GaussianLayerView& v, const double* m2x,
                                                                               double xn_sq, double* h) noexcept {
  gaussian_layer_hidden_body<8, N>(v, m2x, xn_sq, h);
}
#endif

#endif  // GNU vector extensions

/// The best form of the kernel this processor runs (asked once per program).
inline GaussianKernelIsa best_gaussian_kernel_isa() noexcept {
#if defined(DAECTL_GAUSSIAN_KERNEL_X86_VARIANTS)
  static const GaussianKernelIsa isa = [] {
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq")) return GaussianKernelIsa::kAvx512;
    if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return GaussianKernelIsa::kAvx2Fma;
    return GaussianKernelIsa::kBaseline;
  }();
  return isa;
#else
  return GaussianKernelIsa::kBaseline;
#endif
}

/// True if this processor can run `isa` (the baseline always).
inline bool gaussian_kernel_isa_available(GaussianKernelIsa isa) noexcept {
  const GaussianKernelIsa best = best_gaussian_kernel_isa();
  if (isa == GaussianKernelIsa::kBaseline) return true;
  if (isa == GaussianKernelIsa::kAvx2Fma) return best != GaussianKernelIsa::kBaseline;
  return best == GaussianKernelIsa::kAvx512;
}

/// Output accumulation with the form `isa` (which the processor must run; see
/// gaussian_kernel_isa_available): out_i = W(m, i) + Σ_j W(j, i) h_j(x̃).
template <int N, int P>
inline void gaussian_layer_outputs(const GaussianLayerView& v, const double* m2x, double xn_sq, double* out, GaussianKernelIsa isa = best_gaussian_kernel_isa()) noexcept {
#if defined(DAECTL_GAUSSIAN_KERNEL_X86_VARIANTS)
  if (isa == GaussianKernelIsa::kAvx512) return gaussian_layer_outputs_avx512<N, P>(v, m2x, xn_sq, out);
  if (isa == GaussianKernelIsa::kAvx2Fma) return gaussian_layer_outputs_avx2<N, P>(v, m2x, xn_sq, out);
#endif
  static_cast<void>(isa);
#if defined(DAECTL_GAUSSIAN_KERNEL_VECTORISED)
  gaussian_layer_outputs_baseline<N, P>(v, m2x, xn_sq, out);
#else
  const Eigen::Index m = v.num_centres;
  for (Eigen::Index i = 0; i < P; ++i) out[i] = v.weights[i * (m + 1) + m];
  for (Eigen::Index j = 0; j < m; ++j) {
    double d = v.centre_sq_norm[j] + xn_sq;
    for (Eigen::Index k = 0; k < N; ++k) d += v.centres[k * m + j] * m2x[k];
    const double h = std::exp(std::max(d, 0.0) * v.neg_half_inv_width_sq[j]);
    for (Eigen::Index i = 0; i < P; ++i) out[i] += v.weights[i * (m + 1) + j] * h;
  }
#endif
}

/// Hidden layer h_j(x̃), j < m, into h[0 … m − 1], with the form `isa` (as above).
template <int N>
inline void gaussian_layer_hidden(const GaussianLayerView& v, const double* m2x, double xn_sq, double* h,
                                  GaussianKernelIsa isa = best_gaussian_kernel_isa()) noexcept {
#if defined(DAECTL_GAUSSIAN_KERNEL_X86_VARIANTS)
  if (isa == GaussianKernelIsa::kAvx512) return gaussian_layer_hidden_avx512<N>(v, m2x, xn_sq, h);
  if (isa == GaussianKernelIsa::kAvx2Fma) return gaussian_layer_hidden_avx2<N>(v, m2x, xn_sq, h);
#endif
  static_cast<void>(isa);
#if defined(DAECTL_GAUSSIAN_KERNEL_VECTORISED)
  gaussian_layer_hidden_baseline<N>(v, m2x, xn_sq, h);
#else
  const Eigen::Index m = v.num_centres;
  for (Eigen::Index j = 0; j < m; ++j) {
    double d = v.centre_sq_norm[j] + xn_sq;
    for (Eigen::Index k = 0; k < N; ++k) d += v.centres[k * m + j] * m2x[k];
    h[j] = std::exp(std::max(d, 0.0) * v.neg_half_inv_width_sq[j]);
  }
#endif
}

}  // namespace daectl::approximation::detail
