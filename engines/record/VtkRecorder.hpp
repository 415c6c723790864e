// VTK XML frames for ParaView: particles and links as .vtp files, one pair per frame, and a
// .pvd collection that lists them with their times.
#pragma once
#include <string>
#include <vector>

#include "core/Engine.hpp"

namespace mesolith {

class VtkRecorder : public EngineT<VtkRecorder> {
  public:
    static constexpr const char* kName = "record.VTK";
    static void declare(Declaration<VtkRecorder>& d);
    void prepare(Scene& s) override;
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;
    // Writes one frame now (also used by scripts for a final frame).
    void writeFrame(const Scene& s);

    std::string directory;
    std::string name = "scene";
    std::string states = "ABC";
    bool compress = true;

  private:
    struct Frame {
        double time;
        std::string particles, links;
    };
    std::vector<Frame> frames_;
    void writeCollection() const;
};

}  // namespace mesolith
