#include "CheckpointRecorder.hpp"

#include <cstdio>

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void CheckpointRecorder::declare(Declaration<CheckpointRecorder>& d) {
    d.summary("periodic checkpoints of the whole scene, for restart")
        .role(Role::Output)
        .doc("Saves the scene (Scene.save: bodies, interactions, clock, energy books, events, every engine "
             "with its parameters and internal state) every `every` steps, at the end of the step, after "
             "every engine of the list ran, wherever this engine stands in the list. The file is written "
             "atomically (a temporary file, synced, then renamed), so a run killed at any moment leaves "
             "the previous checkpoint intact; ml.Scene.load(path) continues the run bit for bit, and the "
             "CSV recorders then cut their files back to the checkpoint and append. A `{step}` in the path "
             "is replaced by the step number (one file per checkpoint, `keep` of them kept); without it "
             "the file is replaced each time. Python engines' own state (checkpoint_state) is saved only "
             "by scene.save() from Python.");
    d.param("path", &CheckpointRecorder::path, std::string(), "", "checkpoint file; '{step}' becomes the step");
    d.param("keep", &CheckpointRecorder::keep, 0L, "files",
            "with '{step}' in the path: how many of the newest checkpoints to keep (0: all)")
        .range(0, 1e9);
}

void CheckpointRecorder::prepare(Scene&) {
    if (path.empty()) throw ParameterError(std::string(kName) + ".path is empty: give the checkpoint file");
}

std::string CheckpointRecorder::pathAt(long step) const {
    std::string p = path;
    const std::size_t k = p.find("{step}");
    if (k != std::string::npos) {
        char num[32];
        std::snprintf(num, sizeof num, "%09ld", step);
        p.replace(k, 6, num);
    }
    return p;
}

void CheckpointRecorder::action(Scene& s) {
    const std::string p = pathAt(s.step);
    const bool numbered = path.find("{step}") != std::string::npos;
    if (numbered) written_.push_back(p);  // saved with the checkpoint, so a restart prunes as well
    s.requestSave(p, [this, numbered] {
        if (!numbered || keep <= 0) return;
        while (long(written_.size()) > keep) {
            std::remove(written_.front().c_str());
            written_.erase(written_.begin());
        }
    });
}

void CheckpointRecorder::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.texts(pre + "written", written_);
}

void CheckpointRecorder::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    written_ = c.texts(pre + "written");
}

MESOLITH_REGISTER_ENGINE(CheckpointRecorder);

}  // namespace mesolith
