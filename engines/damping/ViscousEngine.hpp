// Shared machinery of the viscous engines: the implicit velocity update of eqs. 10-11,
//   (M + h C) v = M v_half + h F,   h = dt/2,
// where C is the (symmetric, positive semi-definite) damping matrix of the engine, solved by
// the paper's fixed-point iteration where it converges and by conjugate gradients where it
// would not (doc/model.md, "Viscosity").
#pragma once
#include <string>
#include <vector>

#include "core/Engine.hpp"

namespace mesolith {

class ViscousBase : public Engine {
  public:
    double tolerance = 1e-6;
    long max_iter = 100;
    std::string solver = "auto";  // auto, fixed_point, cg

    void implicitKick(Scene& s, double h) override;
    void addForces(Scene& s) override;
    void action(Scene&) override {}
    void saveState(Scene& s, CheckpointWriter& w, const std::string& prefix) override;
    void loadState(Scene& s, const Checkpoint& c, const std::string& prefix) override;

    // Last solve: iterations, solver used (0 fixed point, 1 conjugate gradients), Gershgorin
    // bound of the fixed-point iteration's contraction factor.
    long lastIterations = 0;
    int lastSolver = 0;
    double lastBound = 0.0;

  protected:
    // Selects the links the engine acts on at the current positions (called once per solve
    // and per explicit evaluation).
    virtual void collect(Scene& s) = 0;
    // out = C v for generalized velocities v = (vx, vy, omega) per body.
    virtual void apply(const Scene& s, const std::vector<double>& v, std::vector<double>& out) const = 0;
    // An upper bound of max_i (h / m_i) sum_j |C_ij| over the free degrees of freedom.
    virtual double gershgorin(const Scene& s, double h) = 0;
    // One sweep of the fixed-point iteration: xn_k = vh_k + h (F_k - (C x)_k) / m_k on the free
    // dofs (the others keep x_k); delta = max |xn_k - x_k| and scale = max |xn_k| over the free
    // dofs, both NaN when any term is. The default calls apply() and loops over the dofs; an
    // engine may fuse the two (the same bits: C x summed in the same order).
    virtual void sweep(const Scene& s, double h, const std::vector<double>& mass, const std::vector<uint8_t>& freeDof,
                       const std::vector<double>& vh, const std::vector<double>& F, const std::vector<double>& x,
                       std::vector<double>& xn, double& delta, double& scale);

    template <class E>
    static void declareSolver(Declaration<E>& d);

  private:
    bool solveFixedPoint(const Scene& s, double h, const std::vector<double>& mass, const std::vector<uint8_t>& freeDof,
                         const std::vector<double>& vh, const std::vector<double>& F, std::vector<double>& x);
    bool solveCG(const Scene& s, double h, const std::vector<double>& mass, const std::vector<uint8_t>& freeDof,
                 const std::vector<double>& vh, const std::vector<double>& F, std::vector<double>& x);
    void fail(const Scene& s, double residual) const;
    [[noreturn]] void failFixedPoint(const Scene& s) const;
    bool fpDiverged_ = false;  // last fixed-point solve stopped because its change grew
    double fpChange_ = 0.0;    // relative change max|dv| / max|v| at its last iteration
    double lastPower_ = 0.0;
    bool havePower_ = false;
    std::vector<double> tmp_, tmp2_, xn_;
    std::vector<double> mass_, vh_, F_, x_, start_;
    std::vector<uint8_t> freeDof_;
    uint64_t packedEpoch_ = 0;  // mass_ and freeDof_ are of this epoch
};

template <class E>
void ViscousBase::declareSolver(Declaration<E>& d) {
    d.param("tolerance", &E::tolerance, 1e-6, "1",
            "relative tolerance: fixed point max|dv| <= tolerance max|v|; CG |r| <= tolerance |b|")
        .range(0.0, 1.0, false, false);
    d.param("max_iter", &E::max_iter, 100L, "iterations", "iteration limit of each solve").range(1, 1e9);
    d.param("solver", &E::solver, std::string("auto"), "",
            "'auto' (fixed point where its contraction bound is below 1, else conjugate gradients; CG also "
            "takes over when the fixed point fails), 'fixed_point' (the paper's iteration only; InstabilityError "
            "where it diverges) or 'cg'. The bound is Gershgorin's, (dt/2) max_i sum_j |C_ij| / m_i: for "
            "damping.Pairwise on the lattice 6 eta dt/m, so 'auto' takes CG from eta dt/m = 1/6 on, while the "
            "iteration itself converges up to 2/lambda_max(L), about 2/9");
}

}  // namespace mesolith
