#include "BodyStore.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <unordered_set>

#include "Errors.hpp"
#include "Reduce.hpp"

namespace mesolith {

static std::string fmt(double x) { return std::to_string(x); }

std::size_t BodyStore::add(double x, double y, double m, double r, double I, double th) {
    if (!(m > 0) || !std::isfinite(m))
        throw ParameterError("mass = " + fmt(m) + " is out of range: allowed 0 < mass < inf");
    if (!(r > 0) || !std::isfinite(r))
        throw ParameterError("radius = " + fmt(r) + " is out of range: allowed 0 < radius < inf");
    if (!std::isfinite(x) || !std::isfinite(y)) throw ParameterError("pos must be finite");
    if (!std::isfinite(th)) throw ParameterError("theta must be finite");
    if (I < 0) I = 0.5 * m * r * r;
    if (!(I > 0) || !std::isfinite(I))
        throw ParameterError("inertia = " + fmt(I) + " is out of range: allowed 0 < inertia < inf");
    pos.push_back(x);
    pos.push_back(y);
    vel.push_back(0.0);
    vel.push_back(0.0);
    force.push_back(0.0);
    force.push_back(0.0);
    theta.push_back(th);
    omega.push_back(0.0);
    torque.push_back(0.0);
    mass.push_back(m);
    inertia.push_back(I);
    radius.push_back(r);
    flags.push_back(0u);
    group.push_back(0u);
    // An id-less store stays id-less while the new body's id is its row.
    const std::size_t row = size() - 1;
    if (id_.empty() && nextId != int64_t(row)) {
        id_.reserve(mass.capacity());
        for (std::size_t r = 0; r < row; ++r) id_.push_back(int64_t(r));
    }
    if (!id_.empty() || nextId != int64_t(row)) id_.push_back(nextId);
    ++nextId;
    return row;
}

void BodyStore::reserve(std::size_t n) {
    for (auto* v : {&pos, &vel, &force}) v->reserve(2 * n);
    for (auto* v : {&theta, &omega, &torque, &mass, &inertia, &radius}) v->reserve(n);
    flags.reserve(n);
    group.reserve(n);
    if (hasIds()) id_.reserve(n);
}

void BodyStore::clear() {
    for (auto* v : {&pos, &vel, &force, &theta, &omega, &torque, &mass, &inertia, &radius}) v->clear();
    flags.clear();
    group.clear();
    std::vector<int64_t>().swap(id_);
    nextId = 0;
}

void BodyStore::checkId(long id, const std::string& what) const {
    if (id < 0 || id >= long(size()))
        throw ParameterError(what + ": body id " + std::to_string(id) + " is out of range 0.." +
                             std::to_string(long(size()) - 1));
}

std::vector<int64_t> BodyStore::rowsOf(const int64_t* ids, std::size_t n, const std::string& what) const {
    std::vector<int64_t> out(n);
    if (n == 0) return out;
    // Ids are the rows while nothing was reordered (the common case): no table then.
    bool identity = true;
    for (std::size_t r = 0; r < id_.size() && identity; ++r) identity = id_[r] == int64_t(r);
    if (identity) {
        for (std::size_t q = 0; q < n; ++q) {
            if (ids[q] < 0 || ids[q] >= int64_t(size()))
                throw ParameterError(what + ": unknown body id " + std::to_string(ids[q]) + " (ids are 0.." +
                                     std::to_string(long(size()) - 1) + ")");
            out[q] = ids[q];
        }
        return out;
    }
    std::unordered_map<int64_t, int64_t> row;
    row.reserve(size());
    for (std::size_t r = 0; r < size(); ++r) row.emplace(id_[r], int64_t(r));
    for (std::size_t q = 0; q < n; ++q) {
        auto it = row.find(ids[q]);
        if (it == row.end()) throw ParameterError(what + ": unknown body id " + std::to_string(ids[q]));
        out[q] = it->second;
    }
    return out;
}

template <class Vec>
static void permuteColumn(Vec& v, const std::vector<int64_t>& order, std::size_t width) {
    if (v.empty()) return;
    Vec out(v.size());
    for (std::size_t r = 0; r < order.size(); ++r)
        for (std::size_t c = 0; c < width; ++c) out[width * r + c] = v[width * std::size_t(order[r]) + c];
    v.swap(out);
}

void BodyStore::permute(const std::vector<int64_t>& order) {
    ensureIds();  // the ids move with their bodies
    forEachColumn([&](const char*, auto& col, std::size_t width) { permuteColumn(col, order, width); });
    dropIdentityIds();
}

std::vector<int64_t> BodyStore::ids() const {
    if (hasIds()) return id_;
    std::vector<int64_t> out(size());
    for (std::size_t r = 0; r < out.size(); ++r) out[r] = int64_t(r);
    return out;
}

void BodyStore::ensureIds() {
    if (hasIds() || size() == 0) return;
    id_ = ids();
}

void BodyStore::dropIdentityIds() {
    if (!hasIds() || nextId != int64_t(size())) return;
    for (std::size_t r = 0; r < id_.size(); ++r)
        if (id_[r] != int64_t(r)) return;
    std::vector<int64_t>().swap(id_);
}

std::string BodyStore::checkIds() {
    if (id_.size() != size()) return "the id column has " + std::to_string(id_.size()) + " rows, expected " +
                                    std::to_string(size());
    std::unordered_set<int64_t> seen;
    seen.reserve(size());
    int64_t top = -1;
    for (int64_t v : id_) {
        if (v < 0) return "body id " + std::to_string(v) + " is negative";
        if (!seen.insert(v).second) return "body id " + std::to_string(v) + " appears twice";
        top = std::max(top, v);
    }
    nextId = std::max(nextId, top + 1);
    dropIdentityIds();
    return "";
}

double BodyStore::kineticEnergy() const {
    return deterministicSum(size(), [&](std::size_t i) {
        double vx = vel[2 * i], vy = vel[2 * i + 1];
        return 0.5 * mass[i] * (vx * vx + vy * vy) + 0.5 * inertia[i] * omega[i] * omega[i];
    });
}

}  // namespace mesolith
