#include "ViscousEngine.hpp"

#include <cmath>
#include <sstream>

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Reduce.hpp"
#include "core/Scene.hpp"

namespace mesolith {

namespace {
double dot(const std::vector<double>& a, const std::vector<double>& b) {
    return deterministicSum(a.size(), [&](std::size_t k) { return a[k] * b[k]; });
}
}  // namespace

void ViscousBase::fail(const Scene& s, double residual) const {
    std::ostringstream os;
    os << Scene::labelOf(*this) << ": the implicit viscous velocity update did not converge at step " << s.step
       << " (t = " << s.time << ") within max_iter = " << max_iter << " iterations (relative residual " << residual
       << ", solver '" << solver << "', contraction bound " << lastBound
       << "); reduce dt or eta, raise max_iter, or use solver = 'cg'";
    throw InstabilityError(os.str());
}

void ViscousBase::failFixedPoint(const Scene& s) const {
    std::ostringstream os;
    os << Scene::labelOf(*this) << ": the fixed-point iteration of the implicit viscous velocity update (solver = "
       << "'fixed_point') ";
    if (fpDiverged_)
        os << "diverges at step " << s.step << " (t = " << s.time << "): the change of the velocities grew for 3 "
           << "iterations in a row (iteration " << lastIterations << ", relative change " << fpChange_ << ")";
    else
        os << "did not converge at step " << s.step << " (t = " << s.time << ") within max_iter = " << max_iter
           << " iterations (relative change " << fpChange_ << ", tolerance " << tolerance << ")";
    os << ". It converges only while the spectral radius of (dt/2) M^-1 C is below 1 (damping.Pairwise: "
          "eta dt/m < 2/lambda_max of the Laplacian of the linked pairs, about 2/9 on the triangular lattice); "
          "its Gershgorin bound is "
       << lastBound << " here. "
       << (fpDiverged_ ? "Reduce dt or eta, or use solver = 'auto' or 'cg'"
                       : "Raise max_iter, reduce dt or eta, or use solver = 'auto' or 'cg'");
    throw InstabilityError(os.str());
}

void ViscousBase::sweep(const Scene& s, double h, const std::vector<double>& mass, const std::vector<uint8_t>& freeDof,
                        const std::vector<double>& vh, const std::vector<double>& F, const std::vector<double>& x,
                        std::vector<double>& xn, double& delta, double& scale) {
    std::vector<double>& cx = tmp_;
    apply(s, x, cx);
    const std::size_t n = x.size();
    xn.resize(n);
    double dm = 0.0, am = 0.0;
    bool nan = false;
    for (std::size_t k = 0; k < n; ++k) {
        if (!freeDof[k]) {
            xn[k] = x[k];
            continue;
        }
        const double v = vh[k] + h * (F[k] - cx[k]) / mass[k];
        const double d = std::fabs(v - x[k]), a = std::fabs(v);
        nan |= !(d == d) || !(a == a);
        dm = d > dm ? d : dm;
        am = a > am ? a : am;
        xn[k] = v;
    }
    delta = nan ? NAN : dm;
    scale = nan ? NAN : am;
}

bool ViscousBase::solveFixedPoint(const Scene& s, double h, const std::vector<double>& mass,
                                  const std::vector<uint8_t>& freeDof, const std::vector<double>& vh,
                                  const std::vector<double>& F, std::vector<double>& x) {
    // The paper's iteration: x <- v_half + h/m (F - C x), from the trial x = v_half + h F/m.
    double lastDelta = HUGE_VAL;
    int growing = 0;
    fpDiverged_ = false;
    for (long it = 1; it <= max_iter; ++it) {
        double delta = 0.0, scale = 0.0;
        // Maxima over the dofs (exact, so in any order); NaN when any term is NaN (caught below).
        sweep(s, h, mass, freeDof, vh, F, x, xn_, delta, scale);
        x.swap(xn_);
        lastIterations = it;
        fpChange_ = scale > 0 ? delta / scale : delta;
        // Relative to the largest velocity, so that a body at rest does not divide by zero.
        if (delta <= tolerance * scale || delta == 0.0) return true;
        growing = delta > lastDelta ? growing + 1 : 0;
        if (!std::isfinite(delta) || growing >= 3) {  // diverging
            fpDiverged_ = true;
            return false;
        }
        lastDelta = delta;
    }
    return false;
}

bool ViscousBase::solveCG(const Scene& s, double h, const std::vector<double>& mass, const std::vector<uint8_t>& freeDof,
                          const std::vector<double>& vh, const std::vector<double>& F, std::vector<double>& x) {
    // (M + h C) x = M v_half + h F on the free dofs; blocked dofs keep their value (Dirichlet).
    const std::size_t n = x.size();
    std::vector<double> xb(n, 0.0), y(n, 0.0), b(n, 0.0), r(n), p(n), Ap(n);
    for (std::size_t k = 0; k < n; ++k) (freeDof[k] ? y[k] : xb[k]) = x[k];
    apply(s, xb, tmp_);
    for (std::size_t k = 0; k < n; ++k)
        b[k] = freeDof[k] ? mass[k] * vh[k] + h * F[k] - h * tmp_[k] : 0.0;
    auto A = [&](const std::vector<double>& v, std::vector<double>& out) {
        apply(s, v, out);
        for (std::size_t k = 0; k < n; ++k) out[k] = freeDof[k] ? mass[k] * v[k] + h * out[k] : 0.0;
    };
    A(y, Ap);
    for (std::size_t k = 0; k < n; ++k) p[k] = r[k] = b[k] - Ap[k];
    const double bnorm = std::sqrt(dot(b, b));
    double rr = dot(r, r);
    for (long it = 1; it <= max_iter; ++it) {
        lastIterations = it;
        if (std::sqrt(rr) <= tolerance * bnorm || rr == 0.0) break;
        A(p, Ap);
        const double alpha = rr / dot(p, Ap);
        for (std::size_t k = 0; k < n; ++k) {
            y[k] += alpha * p[k];
            r[k] -= alpha * Ap[k];
        }
        const double rrNew = dot(r, r);
        if (!std::isfinite(rrNew)) return false;
        const double beta = rrNew / rr;
        rr = rrNew;
        for (std::size_t k = 0; k < n; ++k) p[k] = r[k] + beta * p[k];
    }
    for (std::size_t k = 0; k < n; ++k) x[k] = freeDof[k] ? y[k] : xb[k];
    const double rel = bnorm > 0 ? std::sqrt(rr) / bnorm : 0.0;
    if (!(rel <= tolerance) && rr != 0.0) {
        fail(s, rel);
    }
    return true;
}

void ViscousBase::implicitKick(Scene& s, double h) {
    BodyStore& b = s.bodies;
    const std::size_t nb = b.size(), n = 3 * nb;
    collect(s);
    // Work arrays kept between steps (no allocation per step).
    std::vector<double>& mass = mass_;
    std::vector<double>& vh = vh_;
    std::vector<double>& F = F_;
    std::vector<double>& x = x_;
    std::vector<uint8_t>& freeDof = freeDof_;
    vh.resize(n);
    F.resize(n);
    x.resize(n);
    // Masses and blocked dofs change only where the epoch does (Scene::epoch).
    if (packedEpoch_ != s.epoch() || mass.size() != n) {
        mass.resize(n);
        freeDof.resize(n);
        for (std::size_t i = 0; i < nb; ++i) {
            const uint32_t fl = b.flags[i];
            mass[3 * i] = mass[3 * i + 1] = b.mass[i];
            mass[3 * i + 2] = b.inertia[i];
            freeDof[3 * i] = !(fl & BlockX);
            freeDof[3 * i + 1] = !(fl & BlockY);
            freeDof[3 * i + 2] = !(fl & BlockRotation);
        }
        packedEpoch_ = s.epoch();
    }
    for (std::size_t i = 0; i < nb; ++i) {
        vh[3 * i] = b.vel[2 * i];
        vh[3 * i + 1] = b.vel[2 * i + 1];
        vh[3 * i + 2] = b.omega[i];
        F[3 * i] = b.force[2 * i];
        F[3 * i + 1] = b.force[2 * i + 1];
        F[3 * i + 2] = b.torque[i];
    }
    // y / m written y where m = 1 (the same number, without the division's latency).
    for (std::size_t k = 0; k < n; ++k) {
        const double y = h * F[k];
        x[k] = freeDof[k] ? vh[k] + (mass[k] == 1.0 ? y : y / mass[k]) : vh[k];
    }
    lastBound = gershgorin(s, h);
    bool useCG = solver == "cg" || (solver == "auto" && !(lastBound < 1.0));
    if (solver != "auto" && solver != "cg" && solver != "fixed_point")
        throw ParameterError(Scene::labelOf(*this) + ".solver = '" + solver +
                             "' is out of range: allowed 'auto', 'fixed_point', 'cg'");
    lastSolver = 0;
    if (!useCG) {
        start_ = x;
        if (!solveFixedPoint(s, h, mass, freeDof, vh, F, x)) {
            if (solver == "fixed_point") failFixedPoint(s);
            x = start_;
            useCG = true;
        }
    }
    if (useCG) {
        lastSolver = 1;
        solveCG(s, h, mass, freeDof, vh, F, x);
    }
    // New velocities on the free dofs, and the viscous force at them in the body forces.
    apply(s, x, tmp_);
    for (std::size_t i = 0; i < nb; ++i) {
        if (freeDof[3 * i]) b.vel[2 * i] = x[3 * i];
        if (freeDof[3 * i + 1]) b.vel[2 * i + 1] = x[3 * i + 1];
        if (freeDof[3 * i + 2]) b.omega[i] = x[3 * i + 2];
        b.force[2 * i] -= tmp_[3 * i];
        b.force[2 * i + 1] -= tmp_[3 * i + 1];
        b.torque[i] -= tmp_[3 * i + 2];
    }
    // Dissipated power x . C x, trapezoidal over the step.
    const double power = dot(x, tmp_);
    s.energy.dissipated["viscous"] += 0.5 * s.dt() * ((havePower_ ? lastPower_ : power) + power);
    lastPower_ = power;
    havePower_ = true;
    const std::string name = Scene::labelOf(*this);
    s.published[name + ".iterations"] = double(lastIterations);
    s.published[name + ".solver"] = double(lastSolver);
}

void ViscousBase::addForces(Scene& s) {
    BodyStore& b = s.bodies;
    const std::size_t nb = b.size();
    collect(s);
    std::vector<double> v(3 * nb);
    for (std::size_t i = 0; i < nb; ++i) {
        v[3 * i] = b.vel[2 * i];
        v[3 * i + 1] = b.vel[2 * i + 1];
        v[3 * i + 2] = b.omega[i];
    }
    apply(s, v, tmp2_);
    for (std::size_t i = 0; i < nb; ++i) {
        b.force[2 * i] -= tmp2_[3 * i];
        b.force[2 * i + 1] -= tmp2_[3 * i + 1];
        b.torque[i] -= tmp2_[3 * i + 2];
    }
    lastPower_ = dot(v, tmp2_);
    havePower_ = true;
}

void ViscousBase::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.integer(pre + "have_power", havePower_);
    w.real(pre + "last_power", lastPower_);
}

void ViscousBase::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    havePower_ = c.integer(pre + "have_power") != 0;
    lastPower_ = c.real(pre + "last_power");
}

}  // namespace mesolith
