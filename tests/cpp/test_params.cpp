// Unit tests of the engine registry and of the declared, validated engine parameters
// (core/Engine.hpp, core/Params.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/Engine.hpp"
#include "core/Errors.hpp"
#include "engines/damping/CundallDamping.hpp"
#include "engines/load/StressLoad.hpp"
#include "test_util.hpp"

using namespace mesolith;
using mtest::contains;

namespace {

// what() of the ParameterError thrown by f; fails the test if f throws nothing or another type.
template <class F>
std::string parameterErrorOf(F&& f) {
    try {
        f();
    } catch (const ParameterError& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "expected ParameterError, got another exception: " << e.what();
        return {};
    }
    ADD_FAILURE() << "expected ParameterError, nothing thrown";
    return {};
}

// A test-only engine whose member initialisers differ from its declared defaults: it tells
// whether the registry applies the declaration's defaults at creation.
class DefaultsProbe : public EngineT<DefaultsProbe> {
  public:
    static constexpr const char* kName = "test.DefaultsProbe";
    static void declare(Declaration<DefaultsProbe>& d) {
        d.summary("test only").role(Role::Generic);
        d.param("x", &DefaultsProbe::x, 4.5, "1", "a real").range(0.0, 10.0);
        d.param("n", &DefaultsProbe::n, 7L, "1", "an integer").range(1, 100);
        d.param("name", &DefaultsProbe::name, std::string("declared"), "", "a string");
        d.param("v", &DefaultsProbe::v, Vec2{1.0, 2.0}, "1", "a pair");
    }
    void action(Scene&) override {}
    double x = -1.0;
    long n = -1;
    std::string name = "member";
    Vec2 v{0.0, 0.0};
};
MESOLITH_REGISTER_ENGINE(DefaultsProbe);

const char* kEngines[] = {"bond.Linear",     "integrate.Verlet", "load.Stress", "load.Velocity",
                          "damping.Cundall", "record.CSV",       "record.VTK",  "record.SampleStrain"};

}  // namespace

TEST(Registry, KnowsAllEngines) {
    const auto names = EngineRegistry::instance().names();
    for (const char* n : kEngines) {
        EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
        auto e = EngineRegistry::instance().create(n);
        ASSERT_TRUE(e);
        EXPECT_EQ(e->info().name, n);
        EXPECT_EQ(&EngineRegistry::instance().info(n), &e->info());
        EXPECT_FALSE(e->info().summary.empty()) << n;
        // Every engine has the common parameters.
        EXPECT_NE(e->info().find("every"), nullptr) << n;
        EXPECT_NE(e->info().find("label"), nullptr) << n;
    }
    // Roles as the step needs them.
    EXPECT_EQ(EngineRegistry::instance().info("integrate.Verlet").role, Role::Integrator);
    EXPECT_EQ(EngineRegistry::instance().info("bond.Linear").role, Role::Force);
    EXPECT_EQ(EngineRegistry::instance().info("load.Stress").role, Role::Force);
    EXPECT_EQ(EngineRegistry::instance().info("damping.Cundall").role, Role::Force);
    EXPECT_EQ(EngineRegistry::instance().info("record.CSV").role, Role::Output);
    // Each create() is a new instance.
    EXPECT_NE(EngineRegistry::instance().create("bond.Linear"), EngineRegistry::instance().create("bond.Linear"));
}

TEST(Registry, UnknownEngineThrowsListingKnownOnes) {
    const std::string msg = parameterErrorOf([] { EngineRegistry::instance().create("bond.Nonlinear"); });
    EXPECT_TRUE(contains(msg, "bond.Nonlinear")) << msg;
    for (const char* n : kEngines) EXPECT_TRUE(contains(msg, n)) << msg;
    EXPECT_TRUE(contains(parameterErrorOf([] { EngineRegistry::instance().info("nope"); }), "nope"));
}

// Every declared default is what a freshly created engine holds (defaults come from the
// declaration, applied by the registry at creation), for every registered engine.
TEST(Params, DeclaredDefaultsAppliedAtCreation) {
    auto probe = std::dynamic_pointer_cast<DefaultsProbe>(mtest::make("test.DefaultsProbe"));
    ASSERT_TRUE(probe);
    EXPECT_EQ(probe->x, 4.5);
    EXPECT_EQ(probe->n, 7);
    EXPECT_EQ(probe->name, "declared");
    EXPECT_TRUE((probe->v == Vec2{1.0, 2.0}));
    EXPECT_EQ(probe->every, 1);
    for (const std::string& n : EngineRegistry::instance().names()) {
        auto e = mtest::make(n);
        for (const auto& p : e->info().params) {
            EXPECT_TRUE(e->get(p.name) == p.defaultValue) << n << "." << p.name << " = " << valueToString(e->get(p.name))
                                                          << ", declared " << valueToString(p.defaultValue);
            // The default itself passes validation.
            // The default itself passes validation (optional-looking defaults such as an empty
            // body list are of the right type).
            EXPECT_NO_THROW(p.validate(n, p.defaultValue)) << n << "." << p.name;
        }
    }
    // A few literal values from the declarations.
    EXPECT_EQ(std::get<double>(mtest::make("damping.Cundall")->get("alpha")), 0.7);
    EXPECT_EQ(std::get<long>(mtest::make("bond.Linear")->get("every")), 1L);
    EXPECT_EQ(std::get<std::string>(mtest::make("bond.Linear")->get("label")), "");
    EXPECT_EQ(std::get<double>(mtest::make("load.Stress")->get("period")), 1.0);
    EXPECT_EQ(std::get<double>(mtest::make("load.Stress")->get("hold_after")), HUGE_VAL);
    EXPECT_TRUE((std::get<Vec2>(mtest::make("load.Stress")->get("direction")) == Vec2{0.0, -1.0}));
    EXPECT_EQ(std::get<long>(mtest::make("record.CSV")->get("flush_every")), 100L);
    EXPECT_EQ(std::get<std::string>(mtest::make("load.Velocity")->get("dofs")), "xy");
    EXPECT_EQ(std::get<std::string>(mtest::make("record.VTK")->get("states")), "ABC");
}

TEST(Params, SetAndGetRoundTrip) {
    auto e = mtest::make("damping.Cundall");
    e->needsPrepare = false;
    e->set("alpha", 0.25);
    EXPECT_EQ(std::get<double>(e->get("alpha")), 0.25);
    EXPECT_EQ(std::dynamic_pointer_cast<CundallDamping>(e)->alpha, 0.25);  // the member itself
    EXPECT_TRUE(e->needsPrepare);                                         // a change re-prepares
    e->set("every", 5L);
    EXPECT_EQ(e->every, 5);
    EXPECT_TRUE(e->due(10));
    EXPECT_FALSE(e->due(11));
    e->set("label", std::string("damp"));
    EXPECT_EQ(e->label, "damp");
    // Boundaries of the ranges: alpha in [0, 1), every >= 1.
    EXPECT_NO_THROW(e->set("alpha", 0.0));
    EXPECT_NO_THROW(e->set("alpha", std::nextafter(1.0, 0.0)));
    EXPECT_NO_THROW(e->set("every", 1L));
    auto st = mtest::make("load.Stress", "bodies", IdList{1, 2}, "direction", Vec2{3.0, 4.0});
    EXPECT_EQ(std::get<IdList>(st->get("bodies")), (IdList{1, 2}));
    EXPECT_TRUE((std::dynamic_pointer_cast<StressLoad>(st)->direction == Vec2{3.0, 4.0}));
}

TEST(Params, OutOfRangeNamesParameterAndRange) {
    auto damp = mtest::make("damping.Cundall");
    // alpha is declared with range [0, 1): 1.5, 1 and -0.1 are refused, NaN as well.
    for (double bad : {1.5, 1.0, -0.1, std::nan("")}) {
        const std::string msg = parameterErrorOf([&] { damp->set("alpha", bad); });
        EXPECT_TRUE(contains(msg, "damping.Cundall.alpha")) << msg;
        EXPECT_TRUE(contains(msg, "0 <= alpha < 1")) << msg;
    }
    EXPECT_EQ(std::get<double>(damp->get("alpha")), 0.7);  // a refused value changes nothing

    auto stress = mtest::make("load.Stress");
    for (double bad : {0.0, -1.0}) {
        const std::string msg = parameterErrorOf([&] { stress->set("period", bad); });
        EXPECT_TRUE(contains(msg, "load.Stress.period")) << msg;
        EXPECT_TRUE(contains(msg, "0 < period")) << msg;  // positive: open at 0, no upper bound
        EXPECT_TRUE(contains(msg, "[time]")) << msg;      // the unit
    }
    const std::string h = parameterErrorOf([&] { stress->set("hold_after", -1.0); });
    EXPECT_TRUE(contains(h, "0 <= hold_after")) << h;
    const std::string dir = parameterErrorOf([&] { stress->set("direction", Vec2{0.0, HUGE_VAL}); });
    EXPECT_TRUE(contains(dir, "load.Stress.direction")) << dir;

    for (const char* n : kEngines) {
        auto e = mtest::make(n);
        for (long bad : {0L, -3L}) {
            const std::string msg = parameterErrorOf([&] { e->set("every", bad); });
            EXPECT_TRUE(contains(msg, std::string(n) + ".every")) << msg;
            EXPECT_TRUE(contains(msg, "1 <= every <= 1e+15")) << msg;
        }
        EXPECT_EQ(e->every, 1);
    }
}

TEST(Params, WrongTypeThrows) {
    auto damp = mtest::make("damping.Cundall");
    EXPECT_TRUE(contains(parameterErrorOf([&] { damp->set("alpha", 1L); }), "damping.Cundall.alpha must be a float"));
    EXPECT_TRUE(contains(parameterErrorOf([&] { damp->set("alpha", std::string("0.5")); }), "must be a float"));
    EXPECT_TRUE(contains(parameterErrorOf([&] { damp->set("every", 2.0); }), "damping.Cundall.every must be an int"));
    EXPECT_TRUE(contains(parameterErrorOf([&] { damp->set("label", 2.0); }), "must be a str"));
    auto stress = mtest::make("load.Stress");
    EXPECT_TRUE(contains(parameterErrorOf([&] { stress->set("direction", 1.0); }), "must be a pair of floats"));
    EXPECT_TRUE(contains(parameterErrorOf([&] { stress->set("bodies", std::string("top")); }), "body ids"));
    auto vtk = mtest::make("record.VTK");
    EXPECT_TRUE(contains(parameterErrorOf([&] { vtk->set("compress", 1L); }), "must be a bool"));
    auto csv = mtest::make("record.CSV");
    EXPECT_TRUE(contains(parameterErrorOf([&] { csv->set("columns", std::string("time")); }), "list of str"));
    EXPECT_EQ(std::get<double>(damp->get("alpha")), 0.7);
}

TEST(Params, UnknownParameterThrowsListingParameters) {
    auto damp = mtest::make("damping.Cundall");
    const std::string msg = parameterErrorOf([&] { damp->set("alhpa", 0.5); });
    EXPECT_TRUE(contains(msg, "damping.Cundall has no parameter 'alhpa'")) << msg;
    for (const char* p : {"alpha", "every", "label"}) EXPECT_TRUE(contains(msg, p)) << msg;
    auto stress = mtest::make("load.Stress");
    const std::string m2 = parameterErrorOf([&] { stress->set("sigma", 1.0); });
    for (const char* p : {"bodies", "direction", "sigma0", "rate", "hold_after", "amplitude", "period", "length"})
        EXPECT_TRUE(contains(m2, p)) << m2;
    EXPECT_TRUE(contains(parameterErrorOf([&] { damp->get("beta"); }), "'beta'"));
}

TEST(Params, RangeText) {
    ParamInfo p;
    p.name = "x";
    p.type = ParamType::Real;
    EXPECT_EQ(p.rangeText(), "any");
    ParamBuilder(p).positive();
    EXPECT_EQ(p.rangeText(), "0 < x");
    ParamBuilder(p).nonNegative();
    EXPECT_EQ(p.rangeText(), "0 <= x");
    ParamBuilder(p).range(-1, 2.5, false, true);
    EXPECT_EQ(p.rangeText(), "-1 < x <= 2.5");
    EXPECT_NO_THROW(p.validate("e", 2.5));
    EXPECT_THROW(p.validate("e", -1.0), ParameterError);
    EXPECT_THROW(p.validate("e", std::nextafter(2.5, 3.0)), ParameterError);
    p.type = ParamType::String;
    EXPECT_EQ(p.rangeText(), "any");
}
