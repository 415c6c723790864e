// Periodic checkpoints of the whole scene (Scene::save), so that a long run killed or crashed
// loses at most `every` steps: ml.Scene.load(path) continues it bit for bit.
#pragma once
#include <string>
#include <vector>

#include "core/Engine.hpp"

namespace mesolith {

class CheckpointRecorder : public EngineT<CheckpointRecorder> {
  public:
    static constexpr const char* kName = "record.Checkpoint";
    static void declare(Declaration<CheckpointRecorder>& d);
    void prepare(Scene& s) override;
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;
    // The file name for a checkpoint at `step`: path with "{step}" replaced by the step number.
    std::string pathAt(long step) const;

    std::string path;
    long keep = 0;

  private:
    std::vector<std::string> written_;  // for `keep`: the files written by this run, oldest first
};

}  // namespace mesolith
