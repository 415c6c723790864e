#include "BodyStore.hpp"

#include <cmath>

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
    return size() - 1;
}

void BodyStore::reserve(std::size_t n) {
    for (auto* v : {&pos, &vel, &force}) v->reserve(2 * n);
    for (auto* v : {&theta, &omega, &torque, &mass, &inertia, &radius}) v->reserve(n);
    flags.reserve(n);
    group.reserve(n);
}

void BodyStore::clear() {
    for (auto* v : {&pos, &vel, &force, &theta, &omega, &torque, &mass, &inertia, &radius}) v->clear();
    flags.clear();
    group.clear();
}

void BodyStore::checkId(long id, const std::string& what) const {
    if (id < 0 || id >= long(size()))
        throw ParameterError(what + ": body id " + std::to_string(id) + " is out of range 0.." +
                             std::to_string(long(size()) - 1));
}

double BodyStore::kineticEnergy() const {
    return deterministicSum(size(), [&](std::size_t i) {
        double vx = vel[2 * i], vy = vel[2 * i + 1];
        return 0.5 * mass[i] * (vx * vx + vy * vy) + 0.5 * inertia[i] * omega[i] * omega[i];
    });
}

}  // namespace mesolith
