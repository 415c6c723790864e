#include "CsvRecorder.hpp"

#include <cerrno>
#include <cstring>

#include <sys/stat.h>
#include <unistd.h>

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void CsvRecorder::declare(Declaration<CsvRecorder>& d) {
    d.summary("time series of published quantities and energies to CSV")
        .role(Role::Output)
        .doc("Writes a row of named quantities every `every` steps to a CSV file with a header line. "
             "Columns are 'time', 'step', 'dt', any quantity an engine publishes (for example "
             "'axial.stress' from a load.Stress labelled 'axial', 'strain.axial' from "
             "record.SampleStrain) and the energy ledger as 'energy_<name>' (energy_kinetic, "
             "energy_strain, energy_strain_radial, energy_boundary_work, energy_balance, ...; see "
             "Scene.energy()). Without `columns`, it writes time, step, every published quantity and "
             "every energy known at its first row. The file is created (truncated) at the first row; "
             "rows are flushed to disk every `flush_every` rows and when the engine is destroyed.");
    d.param("path", &CsvRecorder::path, std::string(), "", "output file");
    d.param("columns", &CsvRecorder::columns, StringList{}, "", "column names (default: all available)");
    d.param("flush_every", &CsvRecorder::flush_every, 100L, "rows", "rows between flushes to disk").range(1, 1e15);
}

CsvRecorder::~CsvRecorder() {
    if (file_) std::fclose(file_);
}

void CsvRecorder::flush() {
    if (file_) std::fflush(file_);
    rowsSinceFlush_ = 0;
}

std::vector<std::string> CsvRecorder::available(const Scene& s) {
    std::vector<std::string> out{"time", "step", "dt"};
    for (auto& [k, v] : s.published) out.push_back(k);
    for (auto& [k, v] : s.energySummary()) out.push_back("energy_" + k);
    return out;
}

void CsvRecorder::prepare(Scene&) {
    if (path.empty()) throw ParameterError(std::string(kName) + ".path is empty: give the output file");
}

static double lookup(const Scene& s, const std::map<std::string, double>& energy, const std::string& c, bool& ok) {
    ok = true;
    if (c == "time") return s.time;
    if (c == "step") return double(s.step);
    if (c == "dt") return s.dt();
    if (auto it = s.published.find(c); it != s.published.end()) return it->second;
    if (c.rfind("energy_", 0) == 0)
        if (auto it = energy.find(c.substr(7)); it != energy.end()) return it->second;
    ok = false;
    return 0.0;
}

void CsvRecorder::action(Scene& s) {
    const auto energy = s.energySummary();
    if (!file_ && resumeOffset_ >= 0 && openPath_ == path) resume();
    if (!file_ || openPath_ != path) {
        if (file_) std::fclose(file_);
        resolved_ = columns.empty() ? available(s) : std::vector<std::string>(columns.begin(), columns.end());
        for (auto& c : resolved_) {
            bool ok;
            lookup(s, energy, c, ok);
            if (!ok) {
                std::string names;
                for (auto& a : available(s)) names += " " + a;
                throw ParameterError(std::string(kName) + ".columns: unknown column '" + c + "'; available:" + names);
            }
        }
        file_ = std::fopen(path.c_str(), "w");
        if (!file_)
            throw StateError(std::string(kName) + ": cannot open '" + path + "' for writing: " + std::strerror(errno));
        openPath_ = path;
        for (std::size_t k = 0; k < resolved_.size(); ++k) std::fprintf(file_, "%s%s", k ? "," : "", resolved_[k].c_str());
        std::fputc('\n', file_);
    }
    for (std::size_t k = 0; k < resolved_.size(); ++k) {
        bool ok;
        const double v = lookup(s, energy, resolved_[k], ok);
        if (resolved_[k] == "step") std::fprintf(file_, "%s%ld", k ? "," : "", s.step);
        else std::fprintf(file_, "%s%.17g", k ? "," : "", v);
    }
    if (std::fputc('\n', file_) == EOF || std::ferror(file_))
        throw StateError(std::string(kName) + ": write to '" + path + "' failed: " + std::strerror(errno));
    if (++rowsSinceFlush_ >= flush_every) {
        if (std::fflush(file_) != 0)
            throw StateError(std::string(kName) + ": flush of '" + path + "' failed: " + std::strerror(errno));
        rowsSinceFlush_ = 0;
    }
}

// A checkpoint records how far the file was written (flushed and synced first). A restarted
// run cuts the file back to that length at its first row, so the rows a killed run wrote
// after the checkpoint are replaced, neither duplicated nor lost.
void CsvRecorder::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    long offset = resumeOffset_;
    if (file_) {
        rowsSinceFlush_ = 0;
        if (std::fflush(file_) == 0 && (::fsync(::fileno(file_)) == 0 || errno == EINVAL)) {
            offset = std::ftell(file_);
        } else {
            // The file could not take its last rows (disk full: the run already raised a
            // StateError for it). The checkpoint still saves the scene, with the length that is
            // on disk; the rows that did not reach it are lost.
            struct stat st;
            offset = ::fstat(::fileno(file_), &st) == 0 ? long(st.st_size) : 0;
            std::clearerr(file_);
        }
    }
    w.integer(pre + "offset", offset);
    w.text(pre + "open_path", openPath_);
    w.texts(pre + "columns", resolved_);
}

void CsvRecorder::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    resumeOffset_ = long(c.integer(pre + "offset"));
    if (resumeOffset_ < -1) c.fail(std::string(kName) + ": bad file offset");
    openPath_ = c.text(pre + "open_path");
    resolved_ = c.texts(pre + "columns");
}

void CsvRecorder::resume() {
    file_ = std::fopen(path.c_str(), "r+");
    if (!file_)
        throw StateError(std::string(kName) + ": cannot reopen '" + path + "' to continue after a restart: " +
                         std::strerror(errno) + " (the rows up to the checkpoint must be there; set path to start a new file)");
    std::fseek(file_, 0, SEEK_END);
    const long size = std::ftell(file_);
    if (size < resumeOffset_) {
        std::fclose(file_);
        file_ = nullptr;
        throw StateError(std::string(kName) + ": '" + path + "' has " + std::to_string(size) + " bytes, fewer than the " +
                         std::to_string(resumeOffset_) + " written at the checkpoint: not the file of this run");
    }
    if (::ftruncate(::fileno(file_), resumeOffset_) != 0 || std::fseek(file_, resumeOffset_, SEEK_SET) != 0)
        throw StateError(std::string(kName) + ": cannot cut '" + path + "' back to the checkpoint: " + std::strerror(errno));
    resumeOffset_ = -1;
}

MESOLITH_REGISTER_ENGINE(CsvRecorder);

}  // namespace mesolith
