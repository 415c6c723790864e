// One declaration per engine parameter: name, type, default, unit, allowed range and a doc
// string. From this single table come the keyword constructor and the attributes in Python,
// the validation of every value set, the engine reference page in doc/ and (later) the
// checkpoint fields. No macros: an engine lists its fields in a static `declare` function.
#pragma once
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <variant>
#include <vector>

#include "Errors.hpp"

namespace mesolith {

class Engine;

// The value types a parameter may have. Body-id lists are vectors of integers.
using Vec2 = std::array<double, 2>;
using IdList = std::vector<long>;
using StringList = std::vector<std::string>;
using Value = std::variant<double, long, bool, std::string, Vec2, IdList, StringList>;

enum class ParamType { Real, Integer, Boolean, String, Vector2, Ids, Strings };

const char* paramTypeName(ParamType t);
std::string valueToString(const Value& v);

struct ParamInfo {
    std::string name;
    ParamType type = ParamType::Real;
    Value defaultValue;
    std::string unit;  // "1" for dimensionless, "" where a unit makes no sense
    std::string doc;
    // Allowed range for Real and Integer parameters (and for each component of a Vector2).
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool minInclusive = true;
    bool maxInclusive = true;
    // Allowed values of a String parameter (empty: any string).
    std::vector<std::string> choices;
    // A parameter a script may leave unset (value = default) even when it has no meaningful
    // default, such as a body list that defaults to empty.
    std::function<Value(const Engine&)> get;
    std::function<void(Engine&, const Value&)> set;

    std::string rangeText() const;  // "0 < x <= 1", "any", ...
    // Throws ParameterError naming `owner.name` unless v has the right type and range.
    void validate(const std::string& owner, const Value& v) const;
};

// Builder returned by Declaration::param to chain the optional range.
class ParamBuilder {
  public:
    explicit ParamBuilder(ParamInfo& p) : p_(p) {}
    ParamBuilder& range(double lo, double hi, bool loInclusive = true, bool hiInclusive = true) {
        p_.min = lo;
        p_.max = hi;
        p_.minInclusive = loInclusive;
        p_.maxInclusive = hiInclusive;
        return *this;
    }
    ParamBuilder& positive() { return range(0.0, std::numeric_limits<double>::infinity(), false, true); }
    ParamBuilder& nonNegative() { return range(0.0, std::numeric_limits<double>::infinity(), true, true); }
    // A String parameter that takes one of these values.
    ParamBuilder& oneOf(std::vector<std::string> values) {
        p_.choices = std::move(values);
        return *this;
    }

  private:
    ParamInfo& p_;
};

template <class T>
struct ParamTraits;
template <>
struct ParamTraits<double> {
    static constexpr ParamType type = ParamType::Real;
};
template <>
struct ParamTraits<long> {
    static constexpr ParamType type = ParamType::Integer;
};
template <>
struct ParamTraits<bool> {
    static constexpr ParamType type = ParamType::Boolean;
};
template <>
struct ParamTraits<std::string> {
    static constexpr ParamType type = ParamType::String;
};
template <>
struct ParamTraits<Vec2> {
    static constexpr ParamType type = ParamType::Vector2;
};
template <>
struct ParamTraits<IdList> {
    static constexpr ParamType type = ParamType::Ids;
};
template <>
struct ParamTraits<StringList> {
    static constexpr ParamType type = ParamType::Strings;
};

// Role of an engine in the step (see Scene::advance): the integrator moves bodies and calls
// the force engines; force engines add forces and moments; state engines change link states
// after the velocity update (fracture, friction), which triggers a force re-evaluation;
// output engines record; generic engines run where they stand in the list; a viscous engine
// (at most one) is solved implicitly by the integrator in the velocity update.
enum class Role { Integrator, Force, State, Output, Generic, Viscous };
const char* roleName(Role r);

struct EngineInfo {
    std::string name;  // registry name, "bond.Linear"
    Role role = Role::Generic;
    std::string summary;  // one line: what it models
    std::string doc;      // what it models, with the paper's equation numbers
    std::vector<ParamInfo> params;
    // The engine reads the links' last bond outputs, interactions.force (Fr, Fs, M) and
    // interactions.geom (dr, ds, dtheta), or writes them for the links it handles (friction).
    // The bond engines write these columns only while such an engine is in the scene's list
    // (or a script asked for them: Scene::linkOutputRequests); otherwise they are not even
    // allocated (Scene::linkOutputsWanted, doc/ARCHITECTURE.md). At every evaluation they
    // write the force; the geom only while an engine reads it at every step (readsLinkGeom:
    // Python engines), else it is evaluated where it is read (Scene::refreshLinkOutputs: a
    // break's energy, a VTK frame, a checkpoint, a script).
    bool readsLinkOutputs = false;
    bool readsLinkGeom = false;
    const ParamInfo* find(const std::string& n) const {
        for (auto& p : params)
            if (p.name == n) return &p;
        return nullptr;
    }
};

// Passed to E::declare(Declaration<E>&) once, when the engine type is registered.
template <class E>
class Declaration {
  public:
    explicit Declaration(EngineInfo& info) : info_(info) {}
    Declaration& doc(const std::string& d) {
        info_.doc = d;
        return *this;
    }
    Declaration& summary(const std::string& d) {
        info_.summary = d;
        return *this;
    }
    Declaration& role(Role r) {
        info_.role = r;
        return *this;
    }
    Declaration& readsLinkOutputs(bool on = true) {
        info_.readsLinkOutputs = on;
        return *this;
    }
    Declaration& readsLinkGeom(bool on = true) {
        info_.readsLinkGeom = on;
        if (on) info_.readsLinkOutputs = true;
        return *this;
    }
    template <class T, class Base>
    ParamBuilder param(const std::string& name, T Base::*member, const T& def, const std::string& unit,
                       const std::string& doc) {
        ParamInfo p;
        p.name = name;
        p.type = ParamTraits<T>::type;
        p.defaultValue = def;
        p.unit = unit;
        p.doc = doc;
        p.get = [member](const Engine& e) -> Value { return static_cast<const E&>(e).*member; };
        p.set = [member](Engine& e, const Value& v) { static_cast<E&>(e).*member = std::get<T>(v); };
        info_.params.push_back(std::move(p));
        return ParamBuilder(info_.params.back());
    }

  private:
    EngineInfo& info_;
};

}  // namespace mesolith
