// Average stress of the sample (or of a region) from the link forces (bond virial).
#pragma once
#include "core/Engine.hpp"

namespace mesolith {

class VirialStress : public EngineT<VirialStress> {
  public:
    static constexpr const char* kName = "record.VirialStress";
    static void declare(Declaration<VirialStress>& d);
    void action(Scene& s) override;

    Vec2 x_range{0.0, 0.0}, y_range{0.0, 0.0};
    double area = 0.0;
};

}  // namespace mesolith
