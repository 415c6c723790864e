#include "EventCatalog.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void EventCatalog::declare(Declaration<EventCatalog>& d) {
    d.summary("earthquake catalog: micro-events joined in space and time, magnitudes of eq. 12, CSV")
        .role(Role::Output)
        .doc("Reads the link events of the scene (scene.events(): bond breaks from fracture.Combined, slip "
             "onsets and slip ends from friction.States) as micro-events: time, place (link midpoint), mechanism "
             "(tensile break r >= r0, shear break r < r0, slip) and energy, as booked in the energy ledger: for a "
             "break the strain energy the link held (released); for a slip (with slip_work, the default) the "
             "energy the slip dissipated: the static spring's energy released at the onset (released) plus the "
             "sliding friction work of its episode, from the onset until the contact re-locks or departs "
             "(slip_work, a part of dissipated['friction']). A slip episode is one micro-event whose energy grows "
             "while it lasts (read from the links at every call; final at its 'slip_end' event) and whose earthquake "
             "stays open while it slides: its duration ends at the episode's end. So the catalog's energies add up "
             "to released + slip_work of the ledger at every call. Micro-events adjacent in space (sharing a "
             "particle with the event, or within `distance` of one of its micro-events) and in successive steps (at "
             "most `gap` steps after its last micro-event, or while one of its slip episodes goes on) are joined "
             "into one earthquake (the paper's rule); a micro-event that joins several earthquakes merges them. "
             "With hold_vt > 0 a slip episode holds its earthquake only while its contact slides faster than "
             "hold_vt. "
             "Magnitude M = c1 + c2 log10 E (eq. 12; c2 = 2/3 as log E = 11.8 + 1.5 M; c1 = inf: chosen so that "
             "the smallest earthquake so far has M = 0). At every flush (the end of every run() call) the catalog "
             "`path` (id, start and end time and step, energy-weighted centroid x, y, energy, magnitude, number of "
             "links, counts per mechanism, the friction-work part of the energy) and the micro-event log "
             "`micro_path` (with the earthquake id of each micro-event, its episode's end step and time, its "
             "energy at the onset (for a break its whole energy) and the friction work) are rewritten atomically.");
    d.param("path", &EventCatalog::path, std::string(), "", "catalog CSV file");
    d.param("micro_path", &EventCatalog::micro_path, std::string(), "", "micro-event CSV file (empty: none)");
    d.param("distance", &EventCatalog::distance, 0.0, "length",
            "joining distance between micro-events (0: they must share a particle)")
        .nonNegative();
    d.param("gap", &EventCatalog::gap, 1L, "steps", "largest step gap within one earthquake (1: successive steps)")
        .range(0, 1e15);
    d.param("c1", &EventCatalog::c1, HUGE_VAL, "1", "magnitude offset of eq. 12 (inf: smallest event at M = 0)")
        .range(-1e300, HUGE_VAL);
    d.param("c2", &EventCatalog::c2, 2.0 / 3.0, "1", "magnitude slope of eq. 12").positive();
    d.param("slips", &EventCatalog::slips, true, "", "count slip onsets as micro-events (besides breaks)");
    d.param("vt_path", &EventCatalog::vt_path, std::string(), "",
            "with slip_work: a CSV (step, time, micro, vt) of the tangential velocity Vt of every slip episode's "
            "contact at every call while it slides (micro: its row in the micro-event log, which must be written: "
            "micro_path); with it, ml.seismic.rejoin(..., hold_vt=h, vt_log=...) rebuilds this catalog for any "
            "hold_vt h from the log (empty: none). One row per sliding contact and call: large where episodes "
            "are long");
    d.param("hold_vt", &EventCatalog::hold_vt, 0.0, "length/time",
            "with slip_work: a slip episode keeps its earthquake open only while its contact slides faster than "
            "this (|Vt| at the last state check, interactions.vt, > hold_vt); a slower episode still adds its "
            "friction work to its micro-event but no longer extends its earthquake, which closes `gap` steps "
            "after its last activity and stays closed if the contact speeds up again (0: the episode holds it "
            "while the contact slides, whatever its speed)")
        .range(0.0, 1e300);
    d.param("radiation_radius", &EventCatalog::radiation_radius, 0.0, "length",
            "> 0: also book the radiated energy, the energy the damping removes (the ledger's dissipated['viscous'] "
            "+ dissipated['damping'], where the waves of a rupture end), to the micro-events: at every call the "
            "increase since the last call is split over the free bodies (no BlockX, BlockY) in proportion to their "
            "kinetic energy (1/2 m v^2 + 1/2 I omega^2), and each body's part over the source micro-events within "
            "this distance of it, in proportion to E (1 - r / radiation_radius) (E: the micro-event's energy so far, "
            "r: its distance from the body); a source is a micro-event from its step until radiation_coda steps "
            "after its end. What no source takes is the background (published '<label>.radiated_background'). "
            "The micro-event log and the catalog get a column 'radiated' (0: none, the files as before)")
        .nonNegative();
    d.param("radiation_coda", &EventCatalog::radiation_coda, 30L, "steps",
            "with radiation_radius: how many steps after its end (a break: its step; a slip: its episode's end) a "
            "micro-event still takes radiated energy (the ringing of the lattice after the rupture)")
        .range(0, 1e15);
    d.param("slip_work", &EventCatalog::slip_work, true, "",
            "a slip's energy is the energy its episode dissipates (onset spring energy + friction work until it "
            "re-locks or departs; the slip keeps its earthquake open while it slides); false: the onset spring "
            "energy only, an instantaneous micro-event (the catalog before issue 5)");
}

// The energy the damping engines have removed: where the kinetic energy of the waves ends.
static double dampedTotal(const Scene& s) {
    double d = 0.0;
    for (const char* key : {"viscous", "damping"}) {
        const auto it = s.energy.dissipated.find(key);
        if (it != s.energy.dissipated.end()) d += it->second;
    }
    return d;
}

void EventCatalog::prepare(Scene& s) {
    if (radiation_radius > 0.0 && !radiationStarted_) {  // books from here on
        dampedSeen_ = dampedTotal(s);
        radiationStarted_ = true;
    }
    if (path.empty()) throw ParameterError(std::string(kName) + ".path is empty: give the catalog file");
    if (!vt_path.empty() && micro_path.empty())
        throw ParameterError(std::string(kName) + ".vt_path = '" + vt_path +
                             "' needs micro_path: its rows name micro-events by their row in that log");
    dirty_ = true;  // the files exist (with their header) even if no micro-event ever comes
}

bool EventCatalog::joins(const Quake& q, const Micro& m) const {
    if (std::binary_search(q.bodies.begin(), q.bodies.end(), m.i) ||
        std::binary_search(q.bodies.begin(), q.bodies.end(), m.j))
        return true;
    if (distance > 0.0)
        for (std::size_t k : q.micro) {
            const double dx = micro_[k].x - m.x, dy = micro_[k].y - m.y;
            if (dx * dx + dy * dy <= distance * distance) return true;
        }
    return false;
}

void EventCatalog::action(Scene& s) {
    if (consumed_ > s.events.size()) consumed_ = 0;  // the scene's log was cleared
    for (; consumed_ < s.events.size(); ++consumed_) {
        const LinkEvent& e = s.events[consumed_];
        if (e.kind == uint8_t(EventKind::SlipEnd)) {
            // The end of a slip episode: its final work and end; its earthquake may close now.
            if (!slips || !slip_work) continue;
            const auto it = episodes_.find(e.link);
            if (it == episodes_.end()) continue;  // its onset was not read (an older log)
            Micro& m = micro_[it->second];
            m.work = e.energy;
            m.endStep = std::max(m.endStep, e.step);
            m.endTime = std::max(m.endTime, e.time);
            Quake& q = quakes_[std::size_t(m.quake)];
            q.active = std::max(0L, q.active - 1);
            if (hold_vt == 0.0) {  // (with hold_vt, its last fast check extended it)
                q.lastStep = std::max(q.lastStep, e.step);
                q.t1 = std::max(q.t1, e.time);
            }
            episodes_.erase(it);
            dirty_ = true;
            continue;
        }
        uint8_t mech;
        if (e.kind == uint8_t(EventKind::TensileBreak)) mech = 0;
        else if (e.kind == uint8_t(EventKind::ShearBreak)) mech = 1;
        else if (e.kind == uint8_t(EventKind::SlipOnset) && slips) mech = 2;
        else continue;
        Micro m{e.step, e.time, e.link, e.i, e.j, mech, e.energy, e.x, e.y, -1, 0.0, e.step, e.time};
        // Close the earthquakes this step can no longer extend (none with a slip still going on).
        std::vector<std::size_t> stillOpen;
        for (std::size_t q : open_) {
            // (hold_vt > 0: the episodes hold it through lastStep, extended while they slide fast)
            if (m.step - quakes_[q].lastStep > gap && (quakes_[q].active == 0 || hold_vt > 0.0))
                quakes_[q].open = false;
            else stillOpen.push_back(q);
        }
        open_.swap(stillOpen);
        std::vector<std::size_t> hit;
        for (std::size_t q : open_)
            if (joins(quakes_[q], m)) hit.push_back(q);
        const std::size_t idx = micro_.size();
        micro_.push_back(m);
        if (radiation_radius > 0.0) sources_.push_back(idx);
        std::size_t target;
        if (hit.empty()) {
            Quake q{m.step, m.step, m.time, m.time, {}, {}, true, 0};
            quakes_.push_back(q);
            target = quakes_.size() - 1;
            open_.push_back(target);
        } else {
            target = hit.front();  // the oldest; the others merge into it
            for (std::size_t h = 1; h < hit.size(); ++h) {
                Quake& other = quakes_[hit[h]];
                Quake& into = quakes_[target];
                for (std::size_t k : other.micro) micro_[k].quake = long(target);
                into.micro.insert(into.micro.end(), other.micro.begin(), other.micro.end());
                into.bodies.insert(into.bodies.end(), other.bodies.begin(), other.bodies.end());
                into.firstStep = std::min(into.firstStep, other.firstStep);
                into.t0 = std::min(into.t0, other.t0);
                into.lastStep = std::max(into.lastStep, other.lastStep);
                into.t1 = std::max(into.t1, other.t1);
                into.active += other.active;
                other.active = 0;
                other.micro.clear();
                other.bodies.clear();
                other.open = false;
                open_.erase(std::find(open_.begin(), open_.end(), hit[h]));
            }
        }
        Quake& q = quakes_[target];
        micro_[idx].quake = long(target);
        q.micro.push_back(idx);
        // The merged bodies appended above, sorted once; this micro-event's two inserted in place
        // (sorting the whole list per micro-event made the catalog quadratic in a long earthquake).
        if (hit.size() > 1) {
            std::sort(q.bodies.begin(), q.bodies.end());
            q.bodies.erase(std::unique(q.bodies.begin(), q.bodies.end()), q.bodies.end());
        }
        for (const int32_t body : {m.i, m.j}) {
            const auto at = std::lower_bound(q.bodies.begin(), q.bodies.end(), body);
            if (at == q.bodies.end() || *at != body) q.bodies.insert(at, body);
        }
        q.lastStep = std::max(q.lastStep, m.step);
        q.t1 = std::max(q.t1, m.time);
        if (mech == 2 && slip_work) {
            // A slip episode starts (friction.States): one micro-event, open until its slip_end.
            // A link has one episode at a time; an onset without the end of the last one (a
            // log cleared in between) closes the last one where it stands.
            const auto it = episodes_.find(m.link);
            if (it != episodes_.end()) {
                Quake& old = quakes_[std::size_t(micro_[it->second].quake)];
                old.active = std::max(0L, old.active - 1);
            }
            episodes_[m.link] = idx;
            ++q.active;
        }
        dirty_ = true;
    }
    // The work of the episodes still going on, so far (friction.Coulomb's per-link sums): the
    // catalog's energies are the ledger's released + slip_work at every call.
    if (!episodes_.empty() && s.interactions.hasHistory()) {
        const InteractionStore& L = s.interactions;
        for (const int32_t kk : s.nonIntactLinks()) {
            const std::size_t k = std::size_t(kk);
            if (L.state[k] != uint8_t(LinkState::Sliding) || !(L.slipValid[k] & InteractionStore::kSlipEpisode))
                continue;
            const auto it = episodes_.find(int32_t(L.idOf(k)));
            if (it == episodes_.end()) continue;
            Micro& m = micro_[it->second];
            m.work = L.slipW[k];
            m.endStep = s.step;
            m.endTime = s.time;
            if (!vt_path.empty()) vtLog_.push_back(VtCheck{s.step, s.time, int64_t(it->second), L.vt[k]});
            Quake& q = quakes_[std::size_t(m.quake)];
            // hold_vt > 0: a fast episode extends its earthquake only while the earthquake is
            // open by the gap rule (at most gap steps since its last activity), whether or not a
            // later micro-event has come to close it: the catalog of one fault does not depend on
            // activity elsewhere.
            if (hold_vt == 0.0 || (q.open && s.step - q.lastStep <= gap && std::fabs(L.vt[k]) > hold_vt)) {
                q.lastStep = std::max(q.lastStep, s.step);
                q.t1 = std::max(q.t1, s.time);
            }
            dirty_ = true;
        }
    }
    if (radiation_radius > 0.0) bookRadiation(s);
    long n = 0;
    for (const Quake& q : quakes_) n += !q.micro.empty();
    s.published[Scene::labelOf(*this) + ".earthquakes"] = double(n);
    s.published[Scene::labelOf(*this) + ".micro_events"] = double(micro_.size());
}

void EventCatalog::bookRadiation(Scene& s) {
    if (!radiationStarted_) {  // (radiation_radius set after the run's prepare)
        dampedSeen_ = dampedTotal(s);
        radiationStarted_ = true;
    }
    const double damped = dampedTotal(s);
    const double dv = damped - dampedSeen_;
    dampedSeen_ = damped;
    std::size_t kept = 0;
    for (const std::size_t k : sources_)
        if (micro_[k].endStep + radiation_coda >= s.step) sources_[kept++] = k;
    sources_.resize(kept);
    if (dv != 0.0 && std::isfinite(dv) && sources_.empty()) {
        radiatedBackground_ += dv;  // (no source: the bodies need not be looked at)
        dirty_ = true;
    } else if (dv != 0.0 && std::isfinite(dv)) {  // (a NaN ledger stops the run elsewhere)
        const BodyStore& b = s.bodies;
        const std::size_t n = b.size();
        std::vector<double>& ke = keScratch_;
        ke.assign(n, 0.0);
        double K = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            if (b.flags[i] & (BlockX | BlockY)) continue;  // moved by a load: not the waves'
            const double vx = b.vel[2 * i], vy = b.vel[2 * i + 1], w = b.omega[i];
            const double e = 0.5 * b.mass[i] * (vx * vx + vy * vy) + 0.5 * b.inertia[i] * w * w;
            if (std::isfinite(e) && e > 0.0) {
                ke[i] = e;
                K += e;
            }
        }
        if (!(K > 0.0) || !std::isfinite(K)) {
            radiatedBackground_ += dv;
        } else {
            // The sources with an energy > 0 (the others weigh nothing) binned in square cells of
            // the radius, sorted by (cell x, cell y, index), with their place and energy: a body
            // looks at the 3 x 3 cells around its own, each column of three cells one contiguous
            // run of the sorted bins, in a fixed order (deterministic sums).
            const double R = radiation_radius, R2 = R * R;
            struct Binned {
                int64_t cx, cy;
                std::size_t k;
                double x, y, e;
                bool operator<(const Binned& o) const {
                    return cx != o.cx ? cx < o.cx : (cy != o.cy ? cy < o.cy : k < o.k);
                }
            };
            auto cellOf = [R](double v) {  // (clamped: a tiny R may not overflow the cell index)
                return int64_t(std::max(-1e18, std::min(1e18, std::floor(v / R))));
            };
            std::vector<Binned> bins;
            bins.reserve(sources_.size());
            for (const std::size_t k : sources_) {
                const Micro& m = micro_[k];
                const double e = m.energy + m.work;
                if (std::isfinite(m.x) && std::isfinite(m.y) && e > 0.0)
                    bins.push_back(Binned{cellOf(m.x), cellOf(m.y), k, m.x, m.y, e});
            }
            std::sort(bins.begin(), bins.end());
            // (a body farther than R outside the sources' bounding box has none within R)
            double x0 = HUGE_VAL, x1 = -HUGE_VAL, y0 = HUGE_VAL, y1 = -HUGE_VAL;
            for (const Binned& q : bins) {
                x0 = std::min(x0, q.x - R);
                x1 = std::max(x1, q.x + R);
                y0 = std::min(y0, q.y - R);
                y1 = std::max(y1, q.y + R);
            }
            auto cellLess = [](const Binned& a, const std::pair<int64_t, int64_t>& c) {
                return a.cx != c.first ? a.cx < c.first : a.cy < c.second;
            };
            std::vector<std::pair<std::size_t, double>> near;
            double background = 0.0;
            for (std::size_t i = 0; i < n; ++i) {
                if (ke[i] == 0.0) continue;
                const double part = dv * (ke[i] / K);
                const double x = b.pos[2 * i], y = b.pos[2 * i + 1];
                near.clear();
                double W = 0.0;
                if (std::isfinite(x) && std::isfinite(y) && x >= x0 && x <= x1 && y >= y0 && y <= y1) {
                    const int64_t cx = cellOf(x), cy = cellOf(y);
                    for (int64_t ox = cx - 1; ox <= cx + 1; ++ox) {
                        auto at = std::lower_bound(bins.begin(), bins.end(), std::make_pair(ox, cy - 1), cellLess);
                        for (; at != bins.end() && at->cx == ox && at->cy <= cy + 1; ++at) {
                            const double dx = at->x - x, dy = at->y - y, r2 = dx * dx + dy * dy;
                            if (!(r2 < R2)) continue;
                            const double w = at->e * (1.0 - std::sqrt(r2) / R);
                            near.emplace_back(at->k, w);
                            W += w;
                        }
                    }
                }
                if (!(W > 0.0) || !std::isfinite(W)) {
                    background += part;
                    continue;
                }
                for (const auto& [k, w] : near) micro_[k].radiated += part * (w / W);
                radiatedTotal_ += part;
            }
            radiatedBackground_ += background;
        }
        dirty_ = true;
    }
    s.published[Scene::labelOf(*this) + ".radiated"] = radiatedTotal_;
    s.published[Scene::labelOf(*this) + ".radiated_background"] = radiatedBackground_;
}

void EventCatalog::flush() {
    if (dirty_) write();
    dirty_ = false;
}

static std::FILE* openTmp(const std::string& path) {
    std::FILE* f = std::fopen((path + ".tmp").c_str(), "w");
    if (!f) throw StateError("record.Catalog: cannot open '" + path + ".tmp' for writing: " + std::strerror(errno));
    return f;
}

static void closeAndRename(std::FILE* f, const std::string& path) {
    const bool bad = std::ferror(f) != 0;
    if (std::fclose(f) != 0 || bad) throw StateError("record.Catalog: writing '" + path + "' failed: " + std::strerror(errno));
    if (std::rename((path + ".tmp").c_str(), path.c_str()) != 0)
        throw StateError("record.Catalog: cannot rename '" + path + ".tmp': " + std::strerror(errno));
}

void EventCatalog::write() const {
    // Earthquake ids in order of first micro-event; energies and the magnitude offset.
    std::vector<std::size_t> order;
    for (std::size_t q = 0; q < quakes_.size(); ++q)
        if (!quakes_[q].micro.empty()) order.push_back(q);
    std::vector<double> energy(quakes_.size(), 0.0);
    double emin = HUGE_VAL;
    for (std::size_t q : order) {
        for (std::size_t k : quakes_[q].micro) energy[q] += micro_[k].energy + micro_[k].work;
        if (energy[q] > 0) emin = std::min(emin, energy[q]);
    }
    const double off = std::isfinite(c1) ? c1 : (std::isfinite(emin) ? -c2 * std::log10(emin) : 0.0);
    std::vector<long> id(quakes_.size(), -1);
    std::FILE* f = openTmp(path);
    const bool rad = radiation_radius > 0.0;  // the radiated column only where it is booked
    std::fprintf(f, "id,start_time,end_time,start_step,end_step,x,y,energy,magnitude,links,tensile,shear,slip,slip_work%s\n",
                 rad ? ",radiated" : "");
    long next = 0;
    for (std::size_t q : order) {
        const Quake& Q = quakes_[q];
        id[q] = next;
        double wx = 0, wy = 0, w = 0, mx = 0, my = 0, work = 0, radiated = 0;
        long cnt[3] = {0, 0, 0};
        std::vector<int32_t> links;
        for (std::size_t k : Q.micro) {
            const Micro& m = micro_[k];
            const double e = std::max(m.energy + m.work, 0.0);
            work += m.work;
            radiated += m.radiated;
            wx += e * m.x;
            wy += e * m.y;
            w += e;
            mx += m.x;
            my += m.y;
            ++cnt[m.mechanism];
            links.push_back(m.link);
        }
        std::sort(links.begin(), links.end());
        links.erase(std::unique(links.begin(), links.end()), links.end());
        const double nm = double(Q.micro.size());
        const double cx = w > 0 ? wx / w : mx / nm, cy = w > 0 ? wy / w : my / nm;
        const double mag = energy[q] > 0 ? off + c2 * std::log10(energy[q]) : NAN;
        std::fprintf(f, "%ld,%.17g,%.17g,%ld,%ld,%.17g,%.17g,%.17g,%.17g,%zu,%ld,%ld,%ld,%.17g", next, Q.t0, Q.t1,
                     Q.firstStep, Q.lastStep, cx, cy, energy[q], mag, links.size(), cnt[0], cnt[1], cnt[2], work);
        if (rad) std::fprintf(f, ",%.17g", radiated);
        std::fputc('\n', f);
        ++next;
    }
    closeAndRename(f, path);
    if (micro_path.empty()) return;
    // Micro-event -> earthquake id.
    std::vector<long> of(micro_.size(), -1);
    for (std::size_t q : order)
        for (std::size_t k : quakes_[q].micro) of[k] = id[q];
    static const char* mechName[3] = {"tensile", "shear", "slip"};
    f = openTmp(micro_path);
    std::fprintf(f, "step,time,link,i,j,mechanism,energy,x,y,earthquake,end_step,end_time,onset_energy,slip_work%s\n",
                 rad ? ",radiated" : "");
    for (std::size_t k = 0; k < micro_.size(); ++k) {
        const Micro& m = micro_[k];
        std::fprintf(f, "%ld,%.17g,%d,%d,%d,%s,%.17g,%.17g,%.17g,%ld,%ld,%.17g,%.17g,%.17g", m.step, m.time, m.link,
                     m.i, m.j, mechName[m.mechanism], m.energy + m.work, m.x, m.y, of[k], m.endStep, m.endTime, m.energy,
                     m.work);
        if (rad) std::fprintf(f, ",%.17g", m.radiated);
        std::fputc('\n', f);
    }
    closeAndRename(f, micro_path);
    if (vt_path.empty()) return;
    // The checks in call order; within a call in the order of the scene's non-intact links.
    f = openTmp(vt_path);
    std::fprintf(f, "step,time,micro,vt\n");
    for (const VtCheck& v : vtLog_)
        std::fprintf(f, "%ld,%.17g,%lld,%.17g\n", v.step, v.time, static_cast<long long>(v.micro), v.vt);
    closeAndRename(f, vt_path);
}

void EventCatalog::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    std::vector<int64_t> step, quake, endStep;
    std::vector<double> time, energy, x, y, work, endTime, radiated;
    std::vector<int32_t> link, bi, bj;
    std::vector<uint8_t> mech;
    for (auto& m : micro_) {
        step.push_back(m.step);
        time.push_back(m.time);
        link.push_back(m.link);
        bi.push_back(m.i);
        bj.push_back(m.j);
        mech.push_back(m.mechanism);
        energy.push_back(m.energy);
        x.push_back(m.x);
        y.push_back(m.y);
        quake.push_back(m.quake);
        work.push_back(m.work);
        endStep.push_back(m.endStep);
        endTime.push_back(m.endTime);
        radiated.push_back(m.radiated);
    }
    w.copy(pre + "micro/step", step);
    w.copy(pre + "micro/time", time);
    w.copy(pre + "micro/link", link);
    w.copy(pre + "micro/i", bi);
    w.copy(pre + "micro/j", bj);
    w.copy(pre + "micro/mechanism", mech);
    w.copy(pre + "micro/energy", energy);
    w.copy(pre + "micro/x", x);
    w.copy(pre + "micro/y", y);
    w.copy(pre + "micro/quake", quake);
    w.copy(pre + "micro/work", work);
    w.copy(pre + "micro/end_step", endStep);
    w.copy(pre + "micro/end_time", endTime);
    w.copy(pre + "micro/radiated", radiated);
    w.integer(pre + "radiation/started", radiationStarted_);
    w.real(pre + "radiation/damped_seen", dampedSeen_);
    w.real(pre + "radiation/background", radiatedBackground_);
    w.real(pre + "radiation/total", radiatedTotal_);
    w.copy(pre + "radiation/sources", std::vector<int64_t>(sources_.begin(), sources_.end()));
    std::vector<int64_t> first, last, microStart{0}, microIdx, bodyStart{0};
    std::vector<double> t0, t1;
    std::vector<int32_t> bodies;
    std::vector<uint8_t> open;
    std::vector<int64_t> active;
    for (auto& q : quakes_) {
        active.push_back(q.active);
        first.push_back(q.firstStep);
        last.push_back(q.lastStep);
        t0.push_back(q.t0);
        t1.push_back(q.t1);
        open.push_back(q.open);
        microIdx.insert(microIdx.end(), q.micro.begin(), q.micro.end());
        microStart.push_back(int64_t(microIdx.size()));
        bodies.insert(bodies.end(), q.bodies.begin(), q.bodies.end());
        bodyStart.push_back(int64_t(bodies.size()));
    }
    w.copy(pre + "quake/first_step", first);
    w.copy(pre + "quake/last_step", last);
    w.copy(pre + "quake/t0", t0);
    w.copy(pre + "quake/t1", t1);
    w.copy(pre + "quake/open", open);
    w.copy(pre + "quake/micro_start", microStart);
    w.copy(pre + "quake/micro", microIdx);
    w.copy(pre + "quake/body_start", bodyStart);
    w.copy(pre + "quake/bodies", bodies);
    w.copy(pre + "quake/active", active);
    w.copy(pre + "open", std::vector<int64_t>(open_.begin(), open_.end()));
    // The open slip episodes, in link order (the map's order is not deterministic).
    std::vector<std::pair<int32_t, std::size_t>> eps(episodes_.begin(), episodes_.end());
    std::sort(eps.begin(), eps.end());
    std::vector<int32_t> epLink;
    std::vector<int64_t> epMicro;
    for (auto& [l, m] : eps) {
        epLink.push_back(l);
        epMicro.push_back(int64_t(m));
    }
    w.copy(pre + "episode/link", epLink);
    w.copy(pre + "episode/micro", epMicro);
    std::vector<int64_t> vStep, vMicro;
    std::vector<double> vTime, vVt;
    for (const VtCheck& v : vtLog_) {
        vStep.push_back(v.step);
        vTime.push_back(v.time);
        vMicro.push_back(v.micro);
        vVt.push_back(v.vt);
    }
    w.copy(pre + "vt/step", vStep);
    w.copy(pre + "vt/time", vTime);
    w.copy(pre + "vt/micro", vMicro);
    w.copy(pre + "vt/vt", vVt);
    w.integer(pre + "consumed", int64_t(consumed_));
    w.integer(pre + "dirty", dirty_);
}

void EventCatalog::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    const std::string what = std::string(kName) + ": ";
    const auto step = c.get<int64_t>(pre + "micro/step");
    const uint64_t nm = step.size();
    const auto time = c.get<double>(pre + "micro/time", nm);
    const auto link = c.get<int32_t>(pre + "micro/link", nm);
    const auto bi = c.get<int32_t>(pre + "micro/i", nm), bj = c.get<int32_t>(pre + "micro/j", nm);
    const auto mech = c.get<uint8_t>(pre + "micro/mechanism", nm);
    const auto energy = c.get<double>(pre + "micro/energy", nm);
    const auto x = c.get<double>(pre + "micro/x", nm), y = c.get<double>(pre + "micro/y", nm);
    const auto quake = c.get<int64_t>(pre + "micro/quake", nm);
    // Checkpoints before issue 5 have no slip episodes: no work, each micro-event ends where it starts.
    const bool v5 = c.has(pre + "micro/work");
    const auto work = v5 ? c.get<double>(pre + "micro/work", nm) : std::vector<double>(nm, 0.0);
    const auto endStep = v5 ? c.get<int64_t>(pre + "micro/end_step", nm) : step;
    const auto endTime = v5 ? c.get<double>(pre + "micro/end_time", nm) : time;
    // Checkpoints before radiation_radius: nothing radiated booked, not started.
    const bool rv = c.has(pre + "micro/radiated");
    const auto radiated = rv ? c.get<double>(pre + "micro/radiated", nm) : std::vector<double>(nm, 0.0);
    const auto sources = rv ? c.get<int64_t>(pre + "radiation/sources") : std::vector<int64_t>();
    for (std::size_t k = 0; k < sources.size(); ++k)
        if (sources[k] < 0 || uint64_t(sources[k]) >= nm || (k > 0 && sources[k] <= sources[k - 1]))
            c.fail(what + "radiation source index out of range or out of order");
    const auto first = c.get<int64_t>(pre + "quake/first_step");
    const uint64_t nq = first.size();
    const auto last = c.get<int64_t>(pre + "quake/last_step", nq);
    const auto t0 = c.get<double>(pre + "quake/t0", nq), t1 = c.get<double>(pre + "quake/t1", nq);
    const auto open = c.get<uint8_t>(pre + "quake/open", nq);
    const auto microStart = c.get<int64_t>(pre + "quake/micro_start", nq + 1);
    const auto microIdx = c.get<int64_t>(pre + "quake/micro");
    const auto bodyStart = c.get<int64_t>(pre + "quake/body_start", nq + 1);
    const auto bodies = c.get<int32_t>(pre + "quake/bodies");
    const auto openList = c.get<int64_t>(pre + "open");
    const auto active = v5 ? c.get<int64_t>(pre + "quake/active", nq) : std::vector<int64_t>(nq, 0);
    const auto epLink = v5 ? c.get<int32_t>(pre + "episode/link") : std::vector<int32_t>();
    const auto epMicro = v5 ? c.get<int64_t>(pre + "episode/micro", epLink.size()) : std::vector<int64_t>();
    for (int64_t q : quake)
        if (q < -1 || q >= int64_t(nq)) c.fail(what + "earthquake index of a micro-event out of range");
    for (int64_t n : active)
        if (n < 0) c.fail(what + "negative count of slip episodes");
    for (int64_t k : epMicro)
        if (k < 0 || uint64_t(k) >= nm || quake[std::size_t(k)] < 0 || uint64_t(quake[std::size_t(k)]) >= nq)
            c.fail(what + "slip episode index out of range");
    // Checkpoints before vt_path have no checks of the episodes.
    const bool vt = c.has(pre + "vt/step");
    const auto vStep = vt ? c.get<int64_t>(pre + "vt/step") : std::vector<int64_t>();
    const auto vTime = vt ? c.get<double>(pre + "vt/time", vStep.size()) : std::vector<double>();
    const auto vMicro = vt ? c.get<int64_t>(pre + "vt/micro", vStep.size()) : std::vector<int64_t>();
    const auto vVt = vt ? c.get<double>(pre + "vt/vt", vStep.size()) : std::vector<double>();
    for (int64_t k : vMicro)
        if (k < 0 || uint64_t(k) >= nm) c.fail(what + "micro-event index of a slip check out of range");
    const int64_t consumed = c.integer(pre + "consumed");
    auto csrOk = [](const std::vector<int64_t>& start, std::size_t n) {
        if (start.front() != 0 || uint64_t(start.back()) != n) return false;
        for (std::size_t k = 1; k < start.size(); ++k)
            if (start[k] < start[k - 1]) return false;
        return true;
    };
    if (!csrOk(microStart, microIdx.size()) || !csrOk(bodyStart, bodies.size())) c.fail(what + "bad earthquake lists");
    for (int64_t k : microIdx)
        if (k < 0 || uint64_t(k) >= nm) c.fail(what + "micro-event index out of range");
    for (int64_t q : openList)
        if (q < 0 || uint64_t(q) >= nq) c.fail(what + "open earthquake index out of range");
    for (uint8_t m : mech)
        if (m > 2) c.fail(what + "unknown mechanism");
    if (consumed < 0) c.fail(what + "bad event position");
    micro_.clear();
    for (uint64_t k = 0; k < nm; ++k)
        micro_.push_back(Micro{long(step[k]), time[k], link[k], bi[k], bj[k], mech[k], energy[k], x[k], y[k],
                               long(quake[k]), work[k], long(endStep[k]), endTime[k], radiated[k]});
    quakes_.clear();
    for (uint64_t q = 0; q < nq; ++q) {
        Quake Q{long(first[q]), long(last[q]), t0[q], t1[q], {}, {}, open[q] != 0, long(active[q])};
        Q.micro.assign(microIdx.begin() + microStart[q], microIdx.begin() + microStart[q + 1]);
        Q.bodies.assign(bodies.begin() + bodyStart[q], bodies.begin() + bodyStart[q + 1]);
        quakes_.push_back(std::move(Q));
    }
    open_.assign(openList.begin(), openList.end());
    episodes_.clear();
    for (std::size_t k = 0; k < epLink.size(); ++k) episodes_[epLink[k]] = std::size_t(epMicro[k]);
    vtLog_.clear();
    for (std::size_t k = 0; k < vStep.size(); ++k) vtLog_.push_back(VtCheck{long(vStep[k]), vTime[k], vMicro[k], vVt[k]});
    consumed_ = std::size_t(consumed);
    dirty_ = c.integer(pre + "dirty") != 0;
    radiationStarted_ = rv && c.integer(pre + "radiation/started") != 0;
    dampedSeen_ = rv ? c.real(pre + "radiation/damped_seen") : 0.0;
    radiatedBackground_ = rv ? c.real(pre + "radiation/background") : 0.0;
    radiatedTotal_ = rv ? c.real(pre + "radiation/total") : 0.0;
    sources_.assign(sources.begin(), sources.end());
}

MESOLITH_REGISTER_ENGINE(EventCatalog);

}  // namespace mesolith
