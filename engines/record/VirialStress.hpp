// Average stress of the sample (or of a region, or of each cell of a grid over a region) from
// the link forces (bond virial).
#pragma once
#include <string>
#include <vector>

#include "core/Engine.hpp"
#include "core/Scene.hpp"

namespace mesolith {

class VirialStress : public EngineT<VirialStress> {
  public:
    static constexpr const char* kName = "record.VirialStress";
    static void declare(Declaration<VirialStress>& d);
    void prepare(Scene& s) override;
    void action(Scene& s) override;

    Vec2 x_range{0.0, 0.0}, y_range{0.0, 0.0};
    double area = 0.0;
    long cells_x = 0, cells_y = 0;

  private:
    std::string keys_[4];                // <prefix>.xx, .yy, .xy, .axial (prefix: the label, or "stress")
    Scene::SlotCache slots_[4];
    std::vector<std::string> cellKeys_;  // 4 names per cell: xx, yy, xy, s1
    std::vector<Scene::SlotCache> cellSlots_;
    std::vector<double> cellSums_;       // 5 sums per cell: xx, yy, xy, yx virials and the bodies' area
    std::vector<long> cellOf_;           // the cell of each body, -1 outside the grid
};

}  // namespace mesolith
