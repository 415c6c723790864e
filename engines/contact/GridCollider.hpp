// Finds contacts between bodies that are not linked (fragments meeting after failure) with a
// cell grid, and removes contacts that have separated.
#pragma once
#include <unordered_set>
#include <vector>

#include "core/Engine.hpp"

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

  private:
    std::unordered_set<uint64_t> pairs_;
    uint64_t pairsVersion_ = ~uint64_t(0);
};

}  // namespace mesolith
