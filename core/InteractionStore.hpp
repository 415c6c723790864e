// Interactions as columns. Lattice bonds and (later) contacts found by a collider live in the
// same store with the same link-state machine (Wang et al. 2000, states A-D).
//
// Geometry of a link (see doc/theory.md, "Bond kinematics"): d = x_j - x_i, r = |d|. The link
// keeps its direction n0 at creation (or at the anchor of a static friction spring) and the
// rotations theta_i0, theta_j0 of its bodies then. The angle psi_i = angle(n0 -> d) -
// (theta_i - theta_i0), wrapped to (-pi, pi], measures how far the bond has turned against
// body i (the angle between d and the reference direction fixed in body i). Then
//     dr      = r - L0                        radial displacement
//     ds      = a_i psi_i + a_j psi_j         shear displacement at the contact point
//     dtheta  = psi_i - psi_j = (theta_j - theta_i) - (theta_j0 - theta_i0)
// with a_i, a_j the contact-point arms (a_i + a_j = L0 for a lattice bond). A rigid rotation
// of the pair leaves all three zero.
#pragma once
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace mesolith {

class BodyStore;

// The four link states of the paper (Table 1).
enum class LinkState : uint8_t { Intact = 0, Sliding = 1, Locked = 2, Departing = 3 };
// A bond is born intact (lattice); a contact is found by a collider between bodies that were
// never bonded and is never intact.
enum class LinkKind : uint8_t { Bond = 0, Contact = 1 };

struct BondParams {
    double Kr = 0.0, Ks = 0.0, Km = 0.0;  // stiffnesses: force/length, force/length, moment/rad
    // Strengths (criterion 7); infinite = unbreakable.
    double Fr0 = HUGE_VAL, Fs0 = HUGE_VAL, M0 = HUGE_VAL;
    double mu_s = 0.0, mu_d = 0.0;        // static and sliding friction coefficients (states B, C)
    double Kt = -1.0;                     // friction spring stiffness; < 0: Ks, or Kr where Ks = 0
};

class InteractionStore {
  public:
    std::vector<int32_t> i, j;         // the two bodies
    std::vector<uint8_t> state;        // LinkState
    std::vector<double> L0;            // equilibrium length
    std::vector<double> armI, armJ;    // contact-point arms a_i, a_j
    std::vector<double> n0;            // bond direction at the anchor (world frame), 2 per link
    std::vector<double> theta0;        // theta_i, theta_j at the anchor, 2 per link
    std::vector<double> Kr, Ks, Km;    // stiffnesses
    std::vector<double> Fr0, Fs0, M0;  // strengths
    std::vector<double> force;         // last (Fr, Fs, M) per link: Fr > 0 in tension
    std::vector<double> geom;          // last (dr, ds, dtheta) per link
    std::vector<uint8_t> kind;         // LinkKind
    std::vector<double> mu_s, mu_d;    // friction coefficients
    std::vector<double> Kt;            // tangential stiffness of the static friction spring (state C)
    // Static friction (state C): the shear spring is anchored when the link locks: the
    // reference directions are reset to the current bond direction and us0 holds the shear
    // displacement carried over, so ds = us0 + a_i psi_i + a_j psi_j (doc/model.md).
    std::vector<double> us0;
    std::vector<double> vt;            // relative tangential velocity at the contact point, last state check
    // Sliding friction work by the trapezoidal rule (friction.Coulomb): the shear coordinate
    // a_i psi_i + a_j psi_j and the friction force at the last evaluation in state B
    // (slipValid = 0: none yet since the link started sliding).
    std::vector<double> slipS, slipF;
    std::vector<uint8_t> slipValid;

    std::size_t size() const { return i.size(); }
    // Calls f(name, column, values per link) for every column (checkpoints save and load them
    // all through this one list).
    template <class F>
    void forEachColumn(F&& f) {
        f("i", i, 1);
        f("j", j, 1);
        f("state", state, 1);
        f("kind", kind, 1);
        f("L0", L0, 1);
        f("arm_i", armI, 1);
        f("arm_j", armJ, 1);
        f("n0", n0, 2);
        f("theta0", theta0, 2);
        f("Kr", Kr, 1);
        f("Ks", Ks, 1);
        f("Km", Km, 1);
        f("Fr0", Fr0, 1);
        f("Fs0", Fs0, 1);
        f("M0", M0, 1);
        f("force", force, 3);
        f("geom", geom, 3);
        f("mu_s", mu_s, 1);
        f("mu_d", mu_d, 1);
        f("Kt", Kt, 1);
        f("us0", us0, 1);
        f("vt", vt, 1);
        f("slip_s", slipS, 1);
        f("slip_f", slipF, 1);
        f("slip_valid", slipValid, 1);
    }
    // Bonds bodies a and b in their current configuration (equilibrium length = current
    // distance unless L0 > 0 is given). Throws ParameterError on bad ids, a != b violated,
    // negative or NaN stiffness, non-positive strength.
    std::size_t bond(const BodyStore& bodies, long a, long b, const BondParams& p, double L0 = -1.0);
    // A frictional contact between bodies that were never bonded (state Departing until the
    // friction states see them touch; L0 = r_a + r_b).
    std::size_t contact(const BodyStore& bodies, long a, long b, const BondParams& p);
    // Re-anchors the link's reference directions to the current bond direction, with shear
    // offset us (static friction spring; see us0).
    void anchor(const BodyStore& bodies, std::size_t k, double us);
    // Removes the links whose flag is set (keeps the order of the others).
    void remove(const std::vector<uint8_t>& drop);
    void clear();

    // Incremented on every change of the set of links (add, remove, compaction), so that
    // engines can rebuild what they derive from it (adjacency lists).
    uint64_t topologyVersion = 0;
};

// Body -> links adjacency in CSR form, with the sign of the link force for that body
// (+1: the body is j, -1: the body is i). Built in a fixed order so that the per-body
// gather of link forces is deterministic whatever the thread count.
struct Adjacency {
    std::vector<int64_t> start;  // size nBodies + 1
    std::vector<int32_t> link;   // link index
    std::vector<int8_t> side;    // 0: body is i, 1: body is j
    uint64_t version = ~uint64_t(0);
    std::size_t nBodies = 0;
    void build(std::size_t nBodies, const InteractionStore& s);
    bool current(std::size_t nb, const InteractionStore& s) const {
        return version == s.topologyVersion && nBodies == nb;
    }
};

}  // namespace mesolith
