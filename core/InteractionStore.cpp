#include "InteractionStore.hpp"

#include <cmath>

#include "BodyStore.hpp"
#include "Errors.hpp"

namespace mesolith {

static void checkStiffness(const char* name, double k) {
    if (!(k >= 0) || !std::isfinite(k))
        throw ParameterError(std::string(name) + " = " + std::to_string(k) +
                             " is out of range: allowed 0 <= " + name + " < inf");
}
static void checkStrength(const char* name, double s) {
    if (!(s > 0)) throw ParameterError(std::string(name) + " = " + std::to_string(s) +
                                       " is out of range: allowed 0 < " + name + " <= inf");
}

namespace {
void checkParams(const BondParams& p) {
    checkStiffness("Kr", p.Kr);
    checkStiffness("Ks", p.Ks);
    checkStiffness("Km", p.Km);
    checkStrength("Fr0", p.Fr0);
    checkStrength("Fs0", p.Fs0);
    checkStrength("M0", p.M0);
    checkStiffness("mu_s", p.mu_s);
    checkStiffness("mu_d", p.mu_d);
    if (p.Kt >= 0) checkStiffness("Kt", p.Kt);
    if (std::isnan(p.Kt)) throw ParameterError("Kt must not be NaN");
}
}  // namespace

std::size_t InteractionStore::bond(const BodyStore& b, long a, long c, const BondParams& p, double len) {
    b.checkId(a, "bond i");
    b.checkId(c, "bond j");
    if (a == c) throw ParameterError("bond: i and j must be different bodies (got " + std::to_string(a) + " twice)");
    checkParams(p);
    const double dx = b.pos[2 * c] - b.pos[2 * a], dy = b.pos[2 * c + 1] - b.pos[2 * a + 1];
    const double r = std::hypot(dx, dy);
    if (!(r > 0)) throw ParameterError("bond: bodies " + std::to_string(a) + " and " + std::to_string(c) + " coincide");
    if (len <= 0) len = r;
    if (!std::isfinite(len)) throw ParameterError("bond: L0 must be finite");
    // Contact-point arms in proportion to the radii (equal halves for equal particles).
    const double ra = b.radius[a], rc = b.radius[c];
    const double ai = len * ra / (ra + rc), aj = len - ai;
    i.push_back(int32_t(a));
    j.push_back(int32_t(c));
    state.push_back(uint8_t(LinkState::Intact));
    kind.push_back(uint8_t(LinkKind::Bond));
    L0.push_back(len);
    armI.push_back(ai);
    armJ.push_back(aj);
    for (int k = 0; k < 2; ++k) {
        n0.push_back(0.0);
        theta0.push_back(0.0);
    }
    Kr.push_back(p.Kr);
    Ks.push_back(p.Ks);
    Km.push_back(p.Km);
    Fr0.push_back(p.Fr0);
    Fs0.push_back(p.Fs0);
    M0.push_back(p.M0);
    mu_s.push_back(p.mu_s);
    Kt.push_back(p.Kt >= 0 ? p.Kt : (p.Ks > 0 ? p.Ks : p.Kr));
    mu_d.push_back(p.mu_d);
    us0.push_back(0.0);
    vt.push_back(0.0);
    slipS.push_back(0.0);
    slipF.push_back(0.0);
    slipValid.push_back(0);
    for (int k = 0; k < 3; ++k) {
        force.push_back(0.0);
        geom.push_back(0.0);
    }
    anchor(b, size() - 1, 0.0);
    ++topologyVersion;
    return size() - 1;
}

std::size_t InteractionStore::contact(const BodyStore& b, long a, long c, const BondParams& p) {
    b.checkId(a, "contact i");
    b.checkId(c, "contact j");
    const std::size_t k = bond(b, a, c, p, b.radius[a] + b.radius[c]);
    kind[k] = uint8_t(LinkKind::Contact);
    state[k] = uint8_t(LinkState::Departing);
    return k;
}

void InteractionStore::anchor(const BodyStore& b, std::size_t k, double us) {
    const long a = i[k], c = j[k];
    const double dx = b.pos[2 * c] - b.pos[2 * a], dy = b.pos[2 * c + 1] - b.pos[2 * a + 1];
    const double r = std::hypot(dx, dy);
    n0[2 * k] = dx / r;
    n0[2 * k + 1] = dy / r;
    theta0[2 * k] = b.theta[a];
    theta0[2 * k + 1] = b.theta[c];
    us0[k] = us;
}

template <class T>
static void compact(std::vector<T>& v, const std::vector<uint8_t>& drop, int width) {
    std::size_t w = 0;
    for (std::size_t k = 0; k < drop.size(); ++k) {
        if (drop[k]) continue;
        for (int c = 0; c < width; ++c) v[width * w + c] = v[width * k + c];
        ++w;
    }
    v.resize(width * w);
}

void InteractionStore::remove(const std::vector<uint8_t>& drop) {
    if (drop.size() != size()) throw ParameterError("remove: flag array size does not match the links");
    compact(i, drop, 1);
    compact(j, drop, 1);
    compact(state, drop, 1);
    compact(kind, drop, 1);
    compact(slipValid, drop, 1);
    for (auto* v : {&L0, &armI, &armJ, &Kr, &Ks, &Km, &Fr0, &Fs0, &M0, &mu_s, &mu_d, &Kt, &us0, &vt, &slipS, &slipF}) compact(*v, drop, 1);
    for (auto* v : {&n0, &theta0}) compact(*v, drop, 2);
    for (auto* v : {&force, &geom}) compact(*v, drop, 3);
    ++topologyVersion;
}

void InteractionStore::clear() {
    i.clear();
    j.clear();
    state.clear();
    kind.clear();
    slipValid.clear();
    for (auto* v : {&L0, &armI, &armJ, &n0, &theta0, &Kr, &Ks, &Km, &Fr0, &Fs0, &M0, &mu_s, &mu_d, &Kt, &us0, &vt, &slipS, &slipF, &force, &geom})
        v->clear();
    ++topologyVersion;
}

void Adjacency::build(std::size_t nb, const InteractionStore& s) {
    start.assign(nb + 1, 0);
    for (std::size_t k = 0; k < s.size(); ++k) {
        ++start[s.i[k] + 1];
        ++start[s.j[k] + 1];
    }
    for (std::size_t b = 0; b < nb; ++b) start[b + 1] += start[b];
    link.assign(start[nb], 0);
    side.assign(start[nb], 0);
    std::vector<int64_t> fill(start.begin(), start.end() - 1);
    // Links in increasing index order for every body: the gather order is fixed.
    for (std::size_t k = 0; k < s.size(); ++k) {
        int64_t p = fill[s.i[k]]++;
        link[p] = int32_t(k);
        side[p] = 0;
        p = fill[s.j[k]]++;
        link[p] = int32_t(k);
        side[p] = 1;
    }
    version = s.topologyVersion;
    nBodies = nb;
}

}  // namespace mesolith
