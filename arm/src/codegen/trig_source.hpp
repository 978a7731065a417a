#pragma once
/// The sin/cos helpers every generated source carries (written once into its anonymous
/// namespace): sincos_reduced (scalar and SIMD), sincos_lanes (the x86-64-v3/-v4 batch
/// kernels'), fused_sincos (with the libm fallback) and batch_sincos.

namespace chessarm::arm::codegen {

extern const char* const kSincosHelper;

}  // namespace chessarm::arm::codegen
