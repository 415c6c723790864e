#include "Params.hpp"

#include <algorithm>
#include <sstream>

namespace mesolith {

const char* paramTypeName(ParamType t) {
    switch (t) {
        case ParamType::Real: return "float";
        case ParamType::Integer: return "int";
        case ParamType::Boolean: return "bool";
        case ParamType::String: return "str";
        case ParamType::Vector2: return "(float, float)";
        case ParamType::Ids: return "body ids";
        case ParamType::Strings: return "list of str";
    }
    return "?";
}

const char* roleName(Role r) {
    switch (r) {
        case Role::Integrator: return "integrator";
        case Role::Force: return "force";
        case Role::State: return "state";
        case Role::Output: return "output";
        case Role::Generic: return "generic";
        case Role::Viscous: return "viscous";
    }
    return "?";
}

static std::string num(double x) {
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    std::ostringstream os;
    os.precision(10);
    os << x;
    return os.str();
}

std::string valueToString(const Value& v) {
    std::ostringstream os;
    std::visit(
        [&](auto&& x) {
            using T = std::decay_t<decltype(x)>;
            if constexpr (std::is_same_v<T, double>) os << num(x);
            else if constexpr (std::is_same_v<T, long>) os << x;
            else if constexpr (std::is_same_v<T, bool>) os << (x ? "True" : "False");
            else if constexpr (std::is_same_v<T, std::string>) os << '"' << x << '"';
            else if constexpr (std::is_same_v<T, Vec2>) os << '(' << num(x[0]) << ", " << num(x[1]) << ')';
            else if constexpr (std::is_same_v<T, IdList>) os << '[' << x.size() << " ids]";
            else {
                os << '[';
                for (size_t k = 0; k < x.size(); ++k) os << (k ? ", " : "") << '"' << x[k] << '"';
                os << ']';
            }
        },
        v);
    return os.str();
}

std::string ParamInfo::rangeText() const {
    if (type == ParamType::String && !choices.empty()) {
        std::string s = "one of";
        for (std::size_t k = 0; k < choices.size(); ++k) s += (k ? ", '" : " '") + choices[k] + "'";
        return s;
    }
    if (type != ParamType::Real && type != ParamType::Integer && type != ParamType::Vector2) return "any";
    bool loOpen = std::isinf(min), hiOpen = std::isinf(max);
    if (loOpen && hiOpen) return "any";
    std::string s;
    if (!loOpen) s += num(min) + (minInclusive ? " <= " : " < ");
    s += name;
    if (!hiOpen) s += std::string(maxInclusive ? " <= " : " < ") + num(max);
    return s;
}

void ParamInfo::validate(const std::string& owner, const Value& v) const {
    auto where = owner + "." + name;
    auto inRange = [&](double x) {
        if (std::isnan(x)) return false;
        if (minInclusive ? x < min : x <= min) return false;
        if (maxInclusive ? x > max : x >= max) return false;
        return true;
    };
    auto fail = [&](const std::string& got) {
        throw ParameterError(where + " = " + got + " is out of range: allowed " + rangeText() +
                             (unit.empty() || unit == "1" ? "" : " [" + unit + "]"));
    };
    switch (type) {
        case ParamType::Real: {
            auto* x = std::get_if<double>(&v);
            if (!x) throw ParameterError(where + " must be a float");
            if (!inRange(*x)) fail(num(*x));
            break;
        }
        case ParamType::Integer: {
            auto* x = std::get_if<long>(&v);
            if (!x) throw ParameterError(where + " must be an int");
            if (!inRange(double(*x))) fail(std::to_string(*x));
            break;
        }
        case ParamType::Vector2: {
            auto* x = std::get_if<Vec2>(&v);
            if (!x) throw ParameterError(where + " must be a pair of floats");
            if (!inRange((*x)[0]) || !inRange((*x)[1])) fail(valueToString(v));
            break;
        }
        case ParamType::Boolean:
            if (!std::holds_alternative<bool>(v)) throw ParameterError(where + " must be a bool");
            break;
        case ParamType::String:
            if (!std::holds_alternative<std::string>(v)) throw ParameterError(where + " must be a str");
            if (!choices.empty() &&
                std::find(choices.begin(), choices.end(), std::get<std::string>(v)) == choices.end())
                fail("'" + std::get<std::string>(v) + "'");
            break;
        case ParamType::Ids:
            if (!std::holds_alternative<IdList>(v)) throw ParameterError(where + " must be a list of body ids");
            break;
        case ParamType::Strings:
            if (!std::holds_alternative<StringList>(v)) throw ParameterError(where + " must be a list of str");
            break;
    }
}

}  // namespace mesolith
