#include "InteractionStore.hpp"

#include <algorithm>
#include <cmath>
#include <type_traits>
#include <unordered_set>
#include <cstring>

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

Material Material::from(const BondParams& p) {
    Material m;
    m.Kr = p.Kr;
    m.Ks = p.Ks;
    m.Km = p.Km;
    m.Fr0 = p.Fr0;
    m.Fs0 = p.Fs0;
    m.M0 = p.M0;
    m.mu_s = p.mu_s;
    m.mu_d = p.mu_d;
    m.Kt = p.Kt >= 0 ? p.Kt : (p.Ks > 0 ? p.Ks : p.Kr);
    return m;
}

namespace {
// The stiffnesses, strengths and friction coefficients BondParams and Material share.
template <class P>
void checkShared(const P& p) {
    checkStiffness("Kr", p.Kr);
    checkStiffness("Ks", p.Ks);
    checkStiffness("Km", p.Km);
    checkStrength("Fr0", p.Fr0);
    checkStrength("Fs0", p.Fs0);
    checkStrength("M0", p.M0);
    checkStiffness("mu_s", p.mu_s);
    checkStiffness("mu_d", p.mu_d);
    if (std::isnan(p.Kt)) throw ParameterError("Kt must not be NaN");
}
void checkParams(const BondParams& p) {
    checkShared(p);
    if (p.Kt >= 0) checkStiffness("Kt", p.Kt);  // Kt < 0: derived from Ks or Kr
}
std::string bits(const Material& m) { return std::string(reinterpret_cast<const char*>(&m), sizeof(Material)); }
}  // namespace

void checkMaterial(const Material& m) {
    checkShared(m);
    if (std::isinf(m.Kt)) throw ParameterError("Kt = " + std::to_string(m.Kt) + " is out of range: allowed a finite Kt");
}

int32_t InteractionStore::intern(const Material& m) {
    if (last_ >= 0 && std::size_t(last_) < materials.size() &&
        std::memcmp(&materials[last_], &m, sizeof(Material)) == 0)
        return last_;
    if (!indexValid_) {
        index_.clear();
        for (std::size_t k = 0; k < materials.size(); ++k) index_.emplace(bits(materials[k]), int32_t(k));
        indexValid_ = true;
    }
    auto it = index_.find(bits(m));
    if (it != index_.end()) return last_ = it->second;
    if (materials.size() >= std::size_t(INT32_MAX)) throw ParameterError("too many distinct link materials");
    materials.push_back(m);
    ++materialsVersion;
    const int32_t k = int32_t(materials.size() - 1);
    index_.emplace(bits(m), k);
    return last_ = k;
}

void InteractionStore::setMaterials(std::vector<Material> m) {
    materials = std::move(m);
    ++materialsVersion;
    index_.clear();
    indexValid_ = false;
    last_ = -1;
}

void InteractionStore::pruneMaterials() {
    std::vector<int32_t> remap(materials.size(), -1);
    for (int32_t m : material) remap[m] = 0;
    int32_t n = 0;
    for (auto& r : remap)
        if (r == 0) r = n++;
    if (std::size_t(n) == materials.size()) return;
    std::vector<Material> kept(static_cast<std::size_t>(n));
    for (std::size_t k = 0; k < materials.size(); ++k)
        if (remap[k] >= 0) kept[remap[k]] = materials[k];
    for (auto& m : material) m = remap[m];
    setMaterials(std::move(kept));
}

std::vector<double> InteractionStore::materialColumn(const char* name) const {
    for (auto& f : kMaterialFields)
        if (std::strcmp(f.name, name) == 0) {
            std::vector<double> out(materials.size());
            for (std::size_t k = 0; k < materials.size(); ++k) out[k] = materials[k].*(f.member);
            return out;
        }
    throw ParameterError(std::string("unknown material parameter '") + name + "'");
}

static double Material::*fieldOf(const std::string& name) {
    for (auto& f : kMaterialFields)
        if (name == f.name) return f.member;
    std::string all;
    for (auto& f : kMaterialFields) all += std::string(all.empty() ? "" : ", ") + f.name;
    throw ParameterError("unknown link parameter '" + name + "'; parameters: " + all);
}

std::vector<double> InteractionStore::paramColumn(const std::string& name) const {
    const auto mem = fieldOf(name);
    std::vector<double> out(size());
    for (std::size_t k = 0; k < size(); ++k) out[k] = materials[material[k]].*mem;
    return out;
}

// Arguments of setParam / setArms: nValues is 1 or n; without ids, n is every link; every id
// in range. ParameterError naming the column otherwise.
void InteractionStore::checkSetArguments(const std::string& name, const int64_t* ids, std::size_t n,
                                         std::size_t nValues) const {
    if (nValues != 1 && nValues != n)
        throw ParameterError(name + ": " + std::to_string(nValues) + " values given for " + std::to_string(n) + " links");
    if (!ids && n != size())
        throw ParameterError(name + ": " + std::to_string(n) + " values given for " + std::to_string(size()) + " links");
    for (std::size_t q = 0; ids && q < n; ++q)
        if (ids[q] < 0 || uint64_t(ids[q]) >= size())
            throw ParameterError(name + ": link id " + std::to_string(ids[q]) + " is out of range 0.." +
                                 std::to_string(long(size()) - 1));
}

void InteractionStore::setParam(const std::string& name, const int64_t* ids, std::size_t n, const double* values,
                                std::size_t nValues) {
    const auto mem = fieldOf(name);
    // Validate everything first: nothing changes on a bad value or id.
    checkSetArguments(name, ids, n, nValues);
    for (std::size_t q = 0; q < n; ++q) {
        Material m = mat(ids ? std::size_t(ids[q]) : q);
        m.*mem = values[nValues == 1 ? 0 : q];
        checkMaterial(m);
    }
    for (std::size_t q = 0; q < n; ++q) {
        const std::size_t k = ids ? std::size_t(ids[q]) : q;
        Material m = mat(k);
        m.*mem = values[nValues == 1 ? 0 : q];
        material[k] = intern(m);
    }
    pruneMaterials();
    index_.clear();
    indexValid_ = false;
}

void InteractionStore::setParam(std::size_t k, double Material::*member, double value) {
    if (k >= size()) throw ParameterError("link id " + std::to_string(k) + " is out of range");
    Material m = mat(k);
    m.*member = value;
    checkMaterial(m);
    material[k] = intern(m);
}

void InteractionStore::ensureHistory() {
    if (hasHistory() || size() == 0) return;
    us0.assign(size(), 0.0);
    vt.assign(size(), 0.0);
    slipS.assign(size(), 0.0);
    slipF.assign(size(), 0.0);
    slipW.assign(size(), 0.0);
    slipValid.assign(size(), 0);
    slipD.assign(size(), 0.0);
    quiet.assign(size(), 0);
}

bool InteractionStore::halfArms(double len, double ai, double aj) {
    const double h = 0.5 * len;
    return std::memcmp(&ai, &h, sizeof(double)) == 0 && std::memcmp(&aj, &h, sizeof(double)) == 0;
}

void InteractionStore::ensureArms() {
    if (hasArms() || size() == 0) return;
    armI_.resize(size());
    armJ_.resize(size());
    for (std::size_t k = 0; k < size(); ++k) armI_[k] = armJ_[k] = 0.5 * L0[k];
}

void InteractionStore::dropHalfArms() {
    if (!hasArms()) return;
    for (std::size_t k = 0; k < size(); ++k)
        if (!halfArms(L0[k], armI_[k], armJ_[k])) return;
    Column<double>().swap(armI_);
    Column<double>().swap(armJ_);
}

void InteractionStore::setArms(int which, const int64_t* ids, std::size_t n, const double* values,
                               std::size_t nValues) {
    const std::string name = which == 0 ? "arm_i" : "arm_j";
    checkSetArguments(name, ids, n, nValues);
    for (std::size_t q = 0; q < nValues; ++q)
        if (!std::isfinite(values[q]))
            throw ParameterError(name + " = " + std::to_string(values[q]) + " is out of range: allowed a finite arm");
    if (n == 0) return;
    ensureArms();
    Column<double>& col = which == 0 ? armI_ : armJ_;
    for (std::size_t q = 0; q < n; ++q) col[ids ? std::size_t(ids[q]) : q] = values[nValues == 1 ? 0 : q];
}

void InteractionStore::ensureTheta0() {
    if (!theta0.empty() || size() == 0) return;
    theta0.assign(2 * size(), 0.0);
}

void InteractionStore::reserve(std::size_t n) {
    for (auto* v : {&i, &j, &material}) v->reserve(n);
    if (hasIds()) id_.reserve(n);
    for (auto* v : {&state, &kind}) v->reserve(n);
    L0.reserve(n);
    if (hasArms())
        for (auto* v : {&armI_, &armJ_}) v->reserve(n);
    n0.reserve(2 * n);
    if (!theta0.empty()) theta0.reserve(2 * n);
    if (!force.empty()) force.reserve(3 * n);
    if (!geom.empty()) geom.reserve(3 * n);
    if (hasHistory()) {
        for (auto* v : {&us0, &vt, &slipS, &slipF, &slipW, &slipD}) v->reserve(n);
        slipValid.reserve(n);
        quiet.reserve(n);
    }
}

void InteractionStore::pushLink(long a, long c, double len, double ai, double aj, int32_t m) {
    const bool hist = hasHistory(), th = !theta0.empty(), out = !force.empty();
    // The first link whose arms are not 0.5 * L0 materializes the arms of the links before.
    if (!hasArms() && !halfArms(len, ai, aj)) {
        armI_.reserve(i.capacity());
        armJ_.reserve(i.capacity());
        for (std::size_t k = 0; k < size(); ++k) {
            armI_.push_back(0.5 * L0[k]);
            armJ_.push_back(0.5 * L0[k]);
        }
        armI_.push_back(ai);
        armJ_.push_back(aj);
    } else if (hasArms()) {
        armI_.push_back(ai);
        armJ_.push_back(aj);
    }
    i.push_back(int32_t(a));
    j.push_back(int32_t(c));
    state.push_back(uint8_t(LinkState::Intact));
    kind.push_back(uint8_t(LinkKind::Bond));
    L0.push_back(len);
    for (int k = 0; k < 2; ++k) {
        n0.push_back(0.0);
        if (th) theta0.push_back(0.0);
    }
    material.push_back(m);
    // An id-less store stays id-less while the new link's id is its row.
    const std::size_t row = size() - 1;
    if (id_.empty() && nextId != int64_t(row)) {
        id_.reserve(i.capacity());
        for (std::size_t k = 0; k < row; ++k) id_.push_back(int64_t(k));
    }
    if (!id_.empty() || nextId != int64_t(row)) id_.push_back(nextId);
    ++nextId;
    if (ranked) rank.push_back(rankNext++);
    if (hist) {
        us0.push_back(0.0);
        vt.push_back(0.0);
        slipS.push_back(0.0);
        slipF.push_back(0.0);
        slipW.push_back(0.0);
        slipValid.push_back(0);
        slipD.push_back(0.0);
        quiet.push_back(0);
    }
    if (out)
        for (int k = 0; k < 3; ++k) {
            force.push_back(0.0);
            geom.push_back(0.0);
        }
}

void InteractionStore::ensureOutputs() {
    force.resize(3 * size(), 0.0);
    geom.resize(3 * size(), 0.0);
}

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
    pushLink(a, c, len, ai, aj, intern(Material::from(p)));
    anchor(b, size() - 1, 0.0);
    ++topologyVersion;
    return size() - 1;
}

std::size_t InteractionStore::contact(const BodyStore& b, long a, long c, const BondParams& p) {
    b.checkId(a, "contact i");
    b.checkId(c, "contact j");
    const std::size_t k = bond(b, a, c, p, b.radius[a] + b.radius[c]);
    ensureHistory();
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
    ++anchorVersion;
    const double ta = b.theta[a], tc = b.theta[c];
    // +0 is what an empty theta0 means (not -0: theta - (-0) differs from theta - (+0) at -0).
    if (theta0.empty() && !(ta == 0.0 && !std::signbit(ta) && tc == 0.0 && !std::signbit(tc))) ensureTheta0();
    if (!theta0.empty()) {
        theta0[2 * k] = ta;
        theta0[2 * k + 1] = tc;
    }
    if (!hasHistory() && !(us == 0.0 && !std::signbit(us))) ensureHistory();
    if (hasHistory()) us0[k] = us;
}

template <class Vec>
static void compact(Vec& v, const std::vector<uint8_t>& drop, int width) {
    if (v.empty()) return;  // a lazy column not in use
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
    // The ids of the links after a removed one stop being their rows.
    if (!hasIds() && std::any_of(drop.begin(), drop.end(), [](uint8_t d) { return d != 0; })) ensureIds();
    compact(i, drop, 1);
    compact(j, drop, 1);
    compact(material, drop, 1);
    compact(id_, drop, 1);
    compact(rank, drop, 1);
    compact(state, drop, 1);
    compact(kind, drop, 1);
    compact(slipValid, drop, 1);
    compact(quiet, drop, 1);
    for (auto* v : {&L0, &armI_, &armJ_, &us0, &vt, &slipS, &slipF, &slipW, &slipD}) compact(*v, drop, 1);
    for (auto* v : {&n0, &theta0}) compact(*v, drop, 2);
    for (auto* v : {&force, &geom}) compact(*v, drop, 3);
    dropIdentityIds();
    ++topologyVersion;
}

void InteractionStore::permute(const std::vector<int64_t>& order) {
    ensureIds();  // the ids move with their links
    forEachColumn([&](const char*, auto& col, std::size_t width) {
        if (col.empty()) return;  // a lazy column not in use
        std::remove_reference_t<decltype(col)> out(col.size());
        for (std::size_t r = 0; r < order.size(); ++r)
            for (std::size_t c = 0; c < width; ++c) out[width * r + c] = col[width * std::size_t(order[r]) + c];
        col.swap(out);
    });
    if (ranked) {
        std::vector<int64_t> out(rank.size());
        for (std::size_t r = 0; r < order.size(); ++r) out[r] = rank[std::size_t(order[r])];
        rank.swap(out);
    }
    dropIdentityIds();
    ++topologyVersion;
}

std::vector<int64_t> InteractionStore::ids() const {
    if (hasIds()) return id_;
    std::vector<int64_t> out(size());
    for (std::size_t k = 0; k < out.size(); ++k) out[k] = int64_t(k);
    return out;
}

void InteractionStore::ensureIds() {
    if (hasIds() || size() == 0) return;
    id_ = ids();
}

void InteractionStore::dropIdentityIds() {
    if (!hasIds() || nextId != int64_t(size())) return;
    for (std::size_t k = 0; k < id_.size(); ++k)
        if (id_[k] != int64_t(k)) return;
    std::vector<int64_t>().swap(id_);
}

void InteractionStore::ensureRank() {
    if (ranked) return;
    rank.resize(size());
    for (std::size_t k = 0; k < size(); ++k) rank[k] = int64_t(k);
    rankNext = int64_t(size());
    ranked = true;
}

void InteractionStore::dropRank() {
    std::vector<int64_t>().swap(rank);
    ranked = false;
    rankNext = 0;
}

void InteractionStore::appendFrom(InteractionStore& src, const std::vector<int64_t>& rows) {
    if (rows.empty()) return;
    // Lazy columns to the union of both (an empty store keeps its columns empty: the copy
    // below then gives it src's, or none).
    if (src.hasArms() && !hasArms()) ensureArms();
    if (hasArms() && !src.hasArms()) src.ensureArms();
    if (!src.theta0.empty() && theta0.empty()) ensureTheta0();
    if (!theta0.empty() && src.theta0.empty()) src.ensureTheta0();
    if (src.hasHistory() && !hasHistory()) ensureHistory();
    if (hasHistory() && !src.hasHistory()) src.ensureHistory();
    if (!src.force.empty() && force.empty()) ensureOutputs();
    if (!force.empty() && src.force.empty()) src.ensureOutputs();
    // The appended links keep their ids (src's rows are not dst's): both stores hold them.
    src.ensureIds();
    ensureIds();
    forEachColumn([&](const char* name, auto& col, std::size_t w) {
        using V = std::decay_t<decltype(col)>;
        if (std::strcmp(name, "material") == 0) return;
        src.forEachColumn([&](const char* n2, auto& scol, std::size_t) {
            if constexpr (std::is_same_v<std::decay_t<decltype(scol)>, V>) {
                if (std::strcmp(n2, name) != 0 || scol.empty()) return;
                for (int64_t r : rows)
                    col.insert(col.end(), scol.begin() + std::ptrdiff_t(w * std::size_t(r)),
                               scol.begin() + std::ptrdiff_t(w * std::size_t(r + 1)));
            }
        });
    });
    for (int64_t r : rows) material.push_back(intern(src.mat(std::size_t(r))));
    if (ranked && src.ranked)
        for (int64_t r : rows) rank.push_back(src.rank[std::size_t(r)]);
    dropIdentityIds();
    ++topologyVersion;
}

std::string InteractionStore::checkIds() {
    if (id_.size() != size())
        return "the id column has " + std::to_string(id_.size()) + " rows, expected " + std::to_string(size());
    std::unordered_set<int64_t> seen;
    seen.reserve(size());
    int64_t top = -1;
    for (int64_t v : id_) {
        if (v < 0) return "link id " + std::to_string(v) + " is negative";
        if (!seen.insert(v).second) return "link id " + std::to_string(v) + " appears twice";
        top = std::max(top, v);
    }
    nextId = std::max(nextId, top + 1);
    dropIdentityIds();
    return "";
}

void InteractionStore::clear() {
    i.clear();
    j.clear();
    material.clear();
    std::vector<int64_t>().swap(id_);
    nextId = 0;
    dropRank();
    state.clear();
    kind.clear();
    slipValid.clear();
    quiet.clear();
    for (auto* v : {&L0, &armI_, &armJ_, &n0, &theta0, &us0, &vt, &slipS, &slipF, &slipW, &slipD, &force, &geom}) v->clear();
    setMaterials({});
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
