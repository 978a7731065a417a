#pragma once
/// Writes the reachable part of an expression graph as straight-line C++ statements.

#include <string>
#include <vector>

#include "codegen/expr.hpp"

namespace chessarm::arm::codegen {

/// One result of a generated function: `lhs = <value of node>;`, e.g. {"tau[2]", id}.
struct Output {
  std::string lhs;
  int node = -1;
};

/// The body of a function computing `outputs`: one `const double tK = ...;` per reachable
/// operation in dependency order (`std::sin` and `std::cos` of one argument are fused into one
/// sincos call by gcc's sincos pass), then the output assignments. Constants are written
/// with 17 significant digits, so the emitted code evaluates exactly what the graph holds.
/// With a non-empty `sincos_fn`, a live sin/cos pair of one argument is emitted as one call
/// `sincos_fn(arg, &s, &c);` instead (the generated files define it, see generate.cpp).
std::string emit_body(const Graph& graph, const std::vector<Output>& outputs,
                      const std::string& indent = "  ", const std::string& sincos_fn = "");

/// A double literal that round-trips (`%.17g`, always with a '.' or exponent).
std::string literal(double v);

}  // namespace chessarm::arm::codegen
