// Unit tests of the recorders: record.CSV (header + one row per due step) and
// record.SampleStrain.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/Errors.hpp"
#include "core/LinkGeometry.hpp"
#include "core/Scene.hpp"
#include "engines/record/CsvRecorder.hpp"
#include "test_util.hpp"

using namespace mesolith;
namespace fs = std::filesystem;

namespace {

// A temporary file path unique to this process and test, removed at the end.
struct TempPath {
    fs::path path;
    explicit TempPath(const std::string& stem)
        : path(fs::temp_directory_path() / ("mesolith_test_" + stem + "_" + std::to_string(::getpid()) + ".csv")) {
        fs::remove(path);
    }
    ~TempPath() {
        std::error_code ec;
        fs::remove(path, ec);
    }
};

std::vector<std::vector<std::string>> readCsv(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::vector<std::string>> rows;
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, ',')) cells.push_back(c);
        rows.push_back(cells);
    }
    return rows;
}

std::unique_ptr<Scene> oscillator() {
    auto s = std::make_unique<Scene>();
    s->bodies.add(0, 0, 1, 0.5);
    s->bodies.add(0, 1.01, 1, 0.5);
    BondParams p;
    p.Kr = 1000;
    s->interactions.bond(s->bodies, 0, 1, p, 1.0);
    s->engines.push_back(mtest::make("integrate.Verlet"));
    s->engines.push_back(mtest::make("bond.Linear"));
    s->setDt(0.001);
    return s;
}

}  // namespace

// Explicit columns, every 10 steps over 55 steps: the header and rows for steps 10..50, with
// the values the scene had at those steps.
TEST(RecordCSV, HeaderAndOneRowPerDueStep) {
    TempPath tmp("cols");
    auto s = oscillator();
    auto csv = mtest::make("record.CSV", "path", tmp.path.string(), "columns",
                           StringList{"time", "step", "energy_total", "energy_strain_radial"}, "every", 10L);
    s->engines.push_back(csv);
    std::vector<double> totals;
    for (int n = 0; n < 55; ++n) {
        s->advance(1);
        if (s->step % 10 == 0) totals.push_back(s->energySummary().at("total"));
    }
    std::dynamic_pointer_cast<CsvRecorder>(csv)->flush();
    const auto rows = readCsv(tmp.path);
    ASSERT_EQ(rows.size(), 1u + 5u);
    EXPECT_EQ(rows[0], (std::vector<std::string>{"time", "step", "energy_total", "energy_strain_radial"}));
    for (std::size_t r = 1; r < rows.size(); ++r) {
        ASSERT_EQ(rows[r].size(), 4u);
        const long step = std::stol(rows[r][1]);
        EXPECT_EQ(step, long(10 * r));
        EXPECT_EQ(rows[r][1], std::to_string(10 * r));  // step written as an integer
        // time = step * dt (the drift-free clock), written with %.17g, which reads back to
        // the same double.
        EXPECT_EQ(std::stod(rows[r][0]), double(step) * 1e-3);
        // %.17g round-trips a double exactly.
        EXPECT_EQ(std::stod(rows[r][2]), totals[r - 1]);
        EXPECT_GT(std::stod(rows[r][3]), 0.0);
    }
    EXPECT_EQ(csv->calls, 5);
}

// Without columns: time, step, every published quantity and every energy known at the first row.
TEST(RecordCSV, DefaultColumnsAndFlushOnDestruction) {
    TempPath tmp("default");
    {
        auto s = oscillator();
        s->engines.push_back(mtest::make("record.SampleStrain", "top", IdList{1}, "bottom", IdList{0}));
        s->engines.push_back(mtest::make("record.CSV", "path", tmp.path.string(), "every", 3L));
        s->advance(30);
    }  // destroying the scene destroys the recorder, which closes the file
    const auto rows = readCsv(tmp.path);
    ASSERT_EQ(rows.size(), 1u + 10u);
    const auto& h = rows[0];
    auto has = [&](const std::string& c) { return std::find(h.begin(), h.end(), c) != h.end(); };
    EXPECT_EQ(h[0], "time");
    EXPECT_EQ(h[1], "step");
    for (const char* c : {"dt", "strain.axial", "energy_kinetic", "energy_strain", "energy_strain_radial",
                          "energy_total", "energy_balance", "energy_boundary_work"})
        EXPECT_TRUE(has(c)) << c;
    for (std::size_t r = 1; r < rows.size(); ++r) EXPECT_EQ(rows[r].size(), h.size());
    EXPECT_EQ(rows.back()[1], "30");
}

TEST(RecordCSV, BadConfigurationThrows) {
    auto s = oscillator();
    s->engines.push_back(mtest::make("record.CSV"));  // no path
    EXPECT_THROW(s->advance(1), ParameterError);
    TempPath tmp("bad");
    s->engines.back() = mtest::make("record.CSV", "path", tmp.path.string(), "columns", StringList{"time", "nope"});
    try {
        s->advance(1);
        FAIL() << "unknown column accepted";
    } catch (const ParameterError& e) {
        EXPECT_TRUE(mtest::contains(e.what(), "'nope'")) << e.what();
        EXPECT_TRUE(mtest::contains(e.what(), "energy_total")) << e.what();  // lists what is available
    }
    s->engines.back() = mtest::make("record.CSV", "path", std::string("/nonexistent-dir/x/y.csv"));
    EXPECT_THROW(s->advance(1), StateError);
}

// record.SampleStrain: (h - h0)/h0 from the mean y of the top and bottom groups.
TEST(RecordSampleStrain, AxialAndLateralStrain) {
    Scene s;
    s.bodies.add(0, 0, 1, 0.5);
    s.bodies.add(2, 0, 1, 0.5);
    s.bodies.add(0, 4, 1, 0.5);
    s.bodies.add(2, 4, 1, 0.5);
    auto e = mtest::make("record.SampleStrain", "top", IdList{2, 3}, "bottom", IdList{0, 1}, "left", IdList{0, 2},
                         "right", IdList{1, 3});
    e->prepare(s);
    s.bodies.pos[5] = 3.0;  // top left down by 1: mean top y = 3.5, h = 3.5, strain -0.125
    s.bodies.pos[2] = 2.5;  // bottom right x + 0.5: mean right x = 2.25, w = 2.25, strain 0.125
    e->action(s);
    EXPECT_DOUBLE_EQ(s.published.at("strain.axial"), -0.125);
    EXPECT_DOUBLE_EQ(s.published.at("strain.lateral"), 0.125);
    auto bad = mtest::make("record.SampleStrain", "top", IdList{2}, "bottom", IdList{0}, "left", IdList{0});
    EXPECT_THROW(bad->prepare(s), ParameterError);  // left without right
    auto flat = mtest::make("record.SampleStrain", "top", IdList{0}, "bottom", IdList{1});
    EXPECT_THROW(flat->prepare(s), ParameterError);  // same height
}

// record.VirialStress over a grid: the cells' (stress x bodies' area) add up to the virial of
// the links whose both ends lie in the grid; bodies outside the region (and one exactly on its
// upper edge, which lies outside: the region is [x0, x1)) count in no cell. Run under ASan too.
TEST(RecordVirialStress, GridCellsAddUpAndSkipBodiesOutside) {
    Scene s;
    IdList bottom, top;
    mtest::triangularLattice(s, 8, 9, bottom, top, [](long, long) {
        BondParams p;
        p.Kr = 1000;
        p.Ks = 300;
        p.Km = 10;
        return p;
    });
    for (std::size_t i = 0; i < s.bodies.size(); ++i) {  // a deterministic, non-uniform strain
        s.bodies.pos[2 * i] *= 1.0 + 1e-3 * std::sin(double(i));
        s.bodies.pos[2 * i + 1] *= 1.0 - 2e-3 * std::cos(0.7 * double(i));
    }
    s.engines.push_back(mtest::make("integrate.Verlet"));
    s.engines.push_back(mtest::make("bond.Linear"));
    const double x1 = s.bodies.pos[2 * 5];  // body 5 sits on the upper x edge: outside
    auto g = mtest::make("record.VirialStress", "label", std::string("g"), "x_range", Vec2{-0.5, x1}, "y_range",
                         Vec2{-0.5, 4.0}, "cells_x", 3L, "cells_y", 4L);
    s.engines.push_back(g);
    s.setDt(1e-9);
    s.advance(1);
    // the reference: half of each link's virial per end inside [x0, x1) x [y0, y1)
    const auto& b = s.bodies;
    const auto& L = s.interactions;
    auto inside = [&](long i) {
        const double x = b.pos[2 * i], y = b.pos[2 * i + 1];
        return x >= -0.5 && x < x1 && y >= -0.5 && y < 4.0;
    };
    double ref = 0.0, area = 0.0;
    for (std::size_t i = 0; i < b.size(); ++i)
        if (inside(long(i))) area += 2.0 * std::sqrt(3.0) * b.radius[i] * b.radius[i];
    ASSERT_FALSE(inside(5));
    for (std::size_t k = 0; k < L.size(); ++k) {
        const long i = L.i[k], j = L.j[k];
        const double dx = b.pos[2 * j] - b.pos[2 * i], dy = b.pos[2 * j + 1] - b.pos[2 * i + 1];
        const double r = std::hypot(dx, dy);
        double fjx, fjy;
        linkForceOnJ(L.force[3 * k], L.force[3 * k + 1], L.armI(k) + L.armJ(k), 1.0 / r, dx / r, dy / r, fjx, fjy);
        const double v = -fjx * dx;  // xx virial of the force on i
        ref += 0.5 * v * (double(inside(i)) + double(inside(j)));
    }
    double sum = 0.0, cellArea = 0.0;
    for (int iy = 0; iy < 4; ++iy)
        for (int ix = 0; ix < 3; ++ix) {
            const std::string c = "g.cell_" + std::to_string(ix) + "_" + std::to_string(iy);
            double a = 0.0;  // the cell's bodies' area, from the grid's own rule
            for (std::size_t i = 0; i < b.size(); ++i) {
                if (!inside(long(i))) continue;
                const long cx = std::min(2L, long((b.pos[2 * i] + 0.5) / ((x1 + 0.5) / 3)));
                const long cy = std::min(3L, long((b.pos[2 * i + 1] + 0.5) / (4.5 / 4)));
                if (cx == ix && cy == iy) a += 2.0 * std::sqrt(3.0) * b.radius[i] * b.radius[i];
            }
            const double xx = s.published.at(c + ".xx");
            if (a == 0.0) {
                EXPECT_TRUE(std::isnan(xx)) << c;
                continue;
            }
            sum += xx * a;
            cellArea += a;
        }
    EXPECT_NEAR(cellArea, area, 1e-12 * area);
    EXPECT_NEAR(sum, ref, 1e-9 * std::abs(ref) + 1e-12);
    auto bad = mtest::make("record.VirialStress", "cells_x", 2L, "cells_y", 2L);  // a grid without a region
    EXPECT_THROW(bad->prepare(s), ParameterError);
}
