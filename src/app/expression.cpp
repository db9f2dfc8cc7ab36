#include "expression.hpp"

#include <muParser.h>

#include <string_view>

#include <fmt/format.h>

#include "partrans/core/error.hpp"

namespace partrans::app {

Expression::Expression(const std::string& text, const std::string& where)
    : parser_(std::make_unique<mu::Parser>()), vars_(new double[3]{0.5, 0.5, 0.5}), where_(where) {
  try {
    parser_->DefineVar("x", &vars_[0]);
    parser_->DefineVar("y", &vars_[1]);
    parser_->DefineVar("z", &vars_[2]);
    parser_->SetExpr(text);
    (void)parser_->Eval();  // compiles, and reports unknown names now rather than mid-seeding
  } catch (const mu::Parser::exception_type& e) {
    throw ConfigError(fmt::format("{}: '{}' is not a valid expression of x, y, z: {}", where, text, e.GetMsg()));
  }
  // muparser also takes assignments ("x = 1") and lists ("x, y", whose value is the last
  // one): neither is a concentration.
  for (std::size_t i = 0; i < text.size(); ++i)
    if (text[i] == '=' && (i == 0 || std::string_view("<>!=").find(text[i - 1]) == std::string_view::npos) &&
        (i + 1 == text.size() || text[i + 1] != '='))
      throw ConfigError(fmt::format("{}: '{}' is not a valid expression of x, y, z: it assigns (write == to compare)",
                                    where, text));
  if (parser_->GetNumResults() != 1)
    throw ConfigError(fmt::format("{}: '{}' is not a valid expression of x, y, z: expected one value, got {}", where,
                                  text, parser_->GetNumResults()));
}

Expression::~Expression() = default;
Expression::Expression(Expression&&) noexcept = default;
Expression& Expression::operator=(Expression&&) noexcept = default;

double Expression::evaluate(const double (&xyz)[3]) const {
  for (int a = 0; a < 3; ++a) vars_[a] = xyz[a];
  try {
    return parser_->Eval();
  } catch (const mu::Parser::exception_type& e) {
    throw ConfigError(fmt::format("{}: cannot evaluate the expression: {}", where_, e.GetMsg()));
  }
}

}  // namespace partrans::app
