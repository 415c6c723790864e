// Average strains of a rectangular sample from its boundary groups.
#pragma once
#include "core/Engine.hpp"

namespace mesolith {

class SampleStrain : public EngineT<SampleStrain> {
  public:
    static constexpr const char* kName = "record.SampleStrain";
    static void declare(Declaration<SampleStrain>& d);
    void prepare(Scene& s) override;
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;

    IdList top, bottom, left, right;

  private:
    double h0_ = 0.0, w0_ = 0.0;
    static double mean(const Scene& s, const IdList& ids, int c);
};

}  // namespace mesolith
