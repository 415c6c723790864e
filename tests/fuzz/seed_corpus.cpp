// Writes seed checkpoints for the fuzzer into the folder given as argv[1]: small scenes of
// the engines a checkpoint holds state for (fracture, friction, collider, viscosity, catalog).
#include <cmath>
#include <cstdio>
#include <string>

#include "core/Checkpoint.hpp"
#include "core/Scene.hpp"
#include "tests/cpp/test_util.hpp"

using namespace mesolith;

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FOLDER\n", argv[0]);
        return 2;
    }
    const std::string dir = argv[1];
    for (int variant = 0; variant < 3; ++variant) {
        Scene s;
        BondParams p;
        p.Kr = 1000;
        p.Ks = 300;
        p.Km = 40;
        p.Fr0 = 3.0;
        p.Fs0 = 1.5;
        p.M0 = 0.5;
        p.mu_s = 0.6;
        p.mu_d = 0.4;
        IdList top, bottom;
        mtest::triangularLattice(s, 4 + variant, 4 + variant, bottom, top, [&](long, long) { return p; });
        auto& R = EngineRegistry::instance();
        auto add = [&](const char* name) {
            s.engines.push_back(R.create(name));
            return s.engines.back();
        };
        add("integrate.Verlet");
        add("bond.Linear");
        add("friction.Coulomb");
        auto load = add("load.Stress");
        load->set("bodies", Value(top));
        load->set("rate", Value(200.0));
        add("load.Velocity")->set("bodies", Value(bottom));
        add("damping.Pairwise");
        add("fracture.Combined");
        add("contact.Grid");
        add("friction.States");
        auto cat = add("record.Catalog");
        cat->set("path", Value(dir + "/catalog.csv"));
        s.setDt(0.005);
        s.advance(40 + 40 * variant);
        s.save(dir + "/seed" + std::to_string(variant) + ".npz");
    }
    std::remove((dir + "/catalog.csv").c_str());
    return 0;
}
