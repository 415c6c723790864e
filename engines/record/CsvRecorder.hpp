// Time series of published quantities and energies to a CSV file with a header line.
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include "core/Engine.hpp"

namespace mesolith {

class CsvRecorder : public EngineT<CsvRecorder> {
  public:
    static constexpr const char* kName = "record.CSV";
    static void declare(Declaration<CsvRecorder>& d);
    ~CsvRecorder() override;
    void prepare(Scene& s) override;
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;
    // Writes pending rows to disk (also called when the engine is destroyed).
    void flush() override;
    // Available column names at the current state of the scene.
    static std::vector<std::string> available(const Scene& s);

    std::string path;
    StringList columns;
    long flush_every = 100;

  private:
    std::FILE* file_ = nullptr;
    std::string openPath_;
    std::vector<std::string> resolved_;
    long rowsSinceFlush_ = 0;
    long resumeOffset_ = -1;  // after a restart: the file length at the checkpoint
    void resume();
};

}  // namespace mesolith
