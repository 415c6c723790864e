// Finds contacts between bodies that are not linked (fragments meeting after failure) with a
// cell grid, and removes contacts that have separated.
#pragma once
#include <unordered_set>
#include <vector>

#include "core/Engine.hpp"
#include "core/Scene.hpp"

namespace mesolith {

class GridCollider : public EngineT<GridCollider> {
  public:
    static constexpr const char* kName = "contact.Grid";
    static void declare(Declaration<GridCollider>& d);
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;

    double margin = 0.1;
    double Kr = 0.0, Ks = -1.0, mu_s = -1.0, mu_d = -1.0;
    bool always = false;
    long compact_every = 0;  // Scene::compactLinks every this many steps (0: never)
    long found = 0, removed = 0;
    long gridCells = 0;       // cells of the last grid (occupied cells when sparse)
    bool sparseGrid = false;  // the last grid kept only its occupied cells
    // Neighbour lists with a skin (a Verlet list): the skin as a fraction of the largest
    // diameter; 0 = search the grid at every call.
    double skin = 0.1;
    long listBuilds = 0;  // times the lists were built (diagnostics, not saved)

  private:
    std::unordered_set<uint64_t> pairs_;
    uint64_t pairsVersion_ = ~uint64_t(0);
    const Scene* cacheScene_ = nullptr;  // the scene the caches below were derived from
    // Derived from the set of links, cached per topology (as pairs_): which bodies have a
    // link, and the first link of each body (the material of new contacts).
    std::vector<uint8_t> linked_;
    bool anyUnlinked_ = false;
    uint64_t linkedVersion_ = ~uint64_t(0);
    std::size_t linkedLinks_ = 0;
    std::vector<int64_t> firstLink_;
    uint64_t firstVersion_ = ~uint64_t(0);
    std::size_t firstLinks_ = 0;
    // Work arrays of action (kept to avoid allocations per call).
    std::vector<uint8_t> cand_, drop_;
    std::vector<int64_t> start_, fill_, keys_;
    std::vector<int32_t> items_;
    Scene::SlotCache pubFound_, pubRemoved_, pubCells_;
    // Neighbour lists with a skin (see buildLists in the .cpp): body i's unlinked neighbours
    // within 2 rmax (1 + margin) + skin at the positions listX0_ of the build, in CSR form.
    std::vector<int64_t> listStart_;
    std::vector<int32_t> listBody_;
    std::vector<double> listX0_;
    std::size_t listNb_ = 0;
    uint64_t listVersion_ = ~uint64_t(0);
    double listRmax_ = -1.0, listMargin_ = -1.0, listSkin_ = -1.0;
    struct Hit {
        long row, col;
        int64_t j;
        bool operator<(const Hit& o) const {
            return row != o.row ? row < o.row : col != o.col ? col < o.col : j < o.j;
        }
    };
    std::vector<Hit> hits_;
    static bool skinUsable(double extent, double cell, double skinLength);
    bool listsCurrent(const BodyStore& b, const InteractionStore& L, double rmax, double skinLength);
    void buildLists(const BodyStore& b, const InteractionStore& L, double rmax, double skinLength, double xmin,
                    double ymin);
};

}  // namespace mesolith
