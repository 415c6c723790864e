// Earthquakes from link events: micro-events (breaks, slip onsets) adjacent in space and in
// successive steps are joined into one event (Wang et al. 2000, "Simulation of Seismicity"),
// with magnitudes from eq. 12; the catalog and the micro-event log go to CSV files. Optionally
// (radiation_radius) each micro-event also gets the radiated energy: its share of the energy the
// damping removes, from the bodies near it (doc/theory.md 6.3, doc/seismicity.md).
#pragma once
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/Engine.hpp"

namespace mesolith {

class EventCatalog : public EngineT<EventCatalog> {
  public:
    static constexpr const char* kName = "record.Catalog";
    static void declare(Declaration<EventCatalog>& d);
    void prepare(Scene& s) override;
    void action(Scene& s) override;
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;
    void flush() override;

    std::string path, micro_path, vt_path;
    double distance = 0.0;
    long gap = 1;
    double c1 = HUGE_VAL, c2 = 2.0 / 3.0;
    bool slips = true;
    bool slip_work = true;
    double hold_vt = 0.0;  // a slip episode holds its earthquake only while |Vt| > hold_vt (0: always)
    double radiation_radius = 0.0;  // > 0: book the damped (radiated) energy to micro-events within it
    long radiation_coda = 30;       // steps after its end that a micro-event is still a source

    struct Micro {
        long step;
        double time;
        int32_t link, i, j;
        uint8_t mechanism;  // 0 tensile break, 1 shear break, 2 slip onset
        double energy, x, y;
        long quake;         // index into quakes_ (the earthquake it belongs to)
        double work = 0.0;  // slip: the friction work of its episode so far (slip_work)
        long endStep;       // slip: the step its episode ended (or the last step seen while open)
        double endTime;
        double radiated = 0.0;  // (radiation_radius > 0) its share of the damped energy so far
    };
    struct Quake {
        long firstStep, lastStep;
        double t0, t1;
        std::vector<std::size_t> micro;  // indices into micro_
        std::vector<int32_t> bodies;     // sorted
        bool open = true;
        long active = 0;  // slip episodes of its micro-events still going on (keep it open)
    };
    // One check of a slip episode's contact at a call of the catalog (vt_path): its step and
    // time, its micro-event (a row of the micro-event log) and the tangential velocity Vt then.
    struct VtCheck {
        long step;
        double time;
        int64_t micro;
        double vt;
    };
    const std::vector<Micro>& micro() const { return micro_; }
    const std::vector<Quake>& quakes() const { return quakes_; }

  private:
    std::vector<Micro> micro_;
    std::vector<Quake> quakes_;
    std::vector<std::size_t> open_;  // indices of open quakes
    std::unordered_map<int32_t, std::size_t> episodes_;  // link id -> micro-event of its open slip episode
    std::vector<VtCheck> vtLog_;     // (vt_path) every check of every slip episode, in call order
    std::size_t consumed_ = 0;       // scene.events already read
    // The radiated energy (radiation_radius > 0): the damped total last seen, the part booked to
    // no micro-event, and the micro-events that are sources now (increasing index).
    bool radiationStarted_ = false;
    double dampedSeen_ = 0.0, radiatedBackground_ = 0.0, radiatedTotal_ = 0.0;
    std::vector<std::size_t> sources_;
    std::vector<double> keScratch_;  // (bookRadiation: the bodies' kinetic energies, kept between calls)
    void bookRadiation(Scene& s);
    bool dirty_ = false;
    bool joins(const Quake& q, const Micro& m) const;
    void write() const;
};

}  // namespace mesolith
