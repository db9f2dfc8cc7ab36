#pragma once
// A concentration given as an expression of x, y, z in a case file, evaluated with muparser
// (functions sin, cos, exp, sqrt, abs, ..., the constant _pi, and "x < 0.5 ? 1 : 0").
#include <memory>
#include <string>

#include "partrans/core/vec.hpp"

namespace mu {
class Parser;
}

namespace partrans::app {

class Expression {
public:
  /// Compiles `text`; throws ConfigError starting with `where` (file and key) if it is not
  /// a valid expression of x, y, z.
  Expression(const std::string& text, const std::string& where);
  ~Expression();
  Expression(Expression&&) noexcept;
  Expression& operator=(Expression&&) noexcept;

  /// Value at a point (missing coordinates are 0). Not thread-safe: one parser, mutable vars.
  template <std::size_t N>
  double operator()(const std::array<double, N>& x) const {
    double xyz[3] = {0, 0, 0};
    for (std::size_t a = 0; a < N; ++a) xyz[a] = x[a];
    return evaluate(xyz);
  }

private:
  double evaluate(const double (&xyz)[3]) const;
  std::unique_ptr<mu::Parser> parser_;
  std::unique_ptr<double[]> vars_;
  std::string where_;
};

}  // namespace partrans::app
