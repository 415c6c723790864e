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
#include <unordered_map>
#include <vector>

#include "core/Column.hpp"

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

// The parameters of a link, shared by all links made with the same values: the store keeps a
// table of distinct materials and a material index per link (a lattice of one sample has one
// material; heterogeneous strengths get one material per distinct set of values). Kt is
// resolved (never < 0). Nine doubles, no padding: equality is equality of the bits.
struct Material {
    double Kr = 0.0, Ks = 0.0, Km = 0.0;
    double Fr0 = HUGE_VAL, Fs0 = HUGE_VAL, M0 = HUGE_VAL;
    double mu_s = 0.0, mu_d = 0.0;
    double Kt = 0.0;
    static Material from(const BondParams& p);
};
static_assert(sizeof(Material) == 9 * sizeof(double), "Material must have no padding");

// The material parameters by name, in the order of the checkpoint members and the Python API.
struct MaterialField {
    const char* name;
    double Material::*member;
};
constexpr MaterialField kMaterialFields[] = {
    {"Kr", &Material::Kr},   {"Ks", &Material::Ks},     {"Km", &Material::Km},
    {"Fr0", &Material::Fr0}, {"Fs0", &Material::Fs0},   {"M0", &Material::M0},
    {"mu_s", &Material::mu_s}, {"mu_d", &Material::mu_d}, {"Kt", &Material::Kt}};
// Throws ParameterError naming the parameter when a value is out of range (negative or
// non-finite stiffness or friction coefficient, non-positive strength, NaN or infinite Kt).
void checkMaterial(const Material& m);

class InteractionStore {
  public:
    Column<int32_t> i, j;              // the two bodies
    Column<uint8_t> state;             // LinkState
    Column<double> L0;                 // equilibrium length
    // Contact-point arms a_i, a_j, one per link. Empty while every link's arms are exactly
    // 0.5 * L0 bit for bit; read them through armI(k), armJ(k). bond() gives equal radii r the
    // arms len * r / (2 r): len / 2 exactly where r is a power of two (the default lattice,
    // r0 = 4) and in most lattices (their few distinct lengths), but for some r a rounding away
    // from it (about one random length in ten). The first link with other arms
    // fills (materializes) both columns, with 0.5 * L0 for the links before; so does setArms().
    Column<double> armI_, armJ_;
    Column<double> n0;                 // bond direction at the anchor (world frame), 2 per link
    // theta_i, theta_j at the anchor, 2 per link. Empty while every link's is +0 (a lattice of
    // unrotated bodies): theta - (+0) is theta, bit for bit, so theta0I(k) = +0 then. Filled
    // (materialized) by the first link anchored at another value.
    Column<double> theta0;
    Column<int32_t> material;          // index into materials, per link
    std::vector<Material> materials;   // the distinct link parameters (stiffnesses, strengths, friction)
    // The bond outputs of the last force evaluation, 3 per link: force (Fr, Fs, M), Fr > 0 in
    // tension, and geom (dr, ds, dtheta). Empty while nothing reads them (Scene::
    // linkOutputsWanted); ensureOutputs() allocates them (zeros), Scene::refreshLinkOutputs()
    // fills them on demand.
    Column<double> force;
    Column<double> geom;
    Column<uint8_t> kind;              // LinkKind
    // Friction history, used only by links that are not intact (states B, C, D). Empty (all
    // zero) until a link leaves state A or a contact is made (ensureHistory()); then one value
    // per link. Static friction (state C): the shear spring is anchored when the link locks: the
    // reference directions are reset to the current bond direction and us0 holds the shear
    // displacement carried over, so ds = us0 + a_i psi_i + a_j psi_j (doc/model.md).
    Column<double> us0;
    Column<double> vt;                 // relative tangential velocity at the contact point, last state check
    // Sliding friction work by the trapezoidal rule (friction.Coulomb): the shear coordinate
    // a_i psi_i + a_j psi_j and the friction force at the last evaluation in state B
    // (slipValid bit 0 = 0: none yet since the link started sliding). slipValid bit 1 (value 2):
    // the link slides in a slip episode (friction.States set it at a slip onset, C -> B; it ends
    // when the link re-locks or departs), and slipW holds the friction work of that episode so
    // far (friction.Coulomb; record.Catalog adds it to the slip's micro-event).
    Column<double> slipS, slipF, slipW;
    Column<uint8_t> slipValid;
    // slipD: the slip distance of the episode so far, sum of |increments| of a_i psi_i + a_j psi_j
    // (friction.Coulomb; the slip-weakening coordinate of its d_c). quiet: the consecutive state
    // checks at which the sliding link's Vt counted as vanished (friction.States relock_steps),
    // signed: + or - the direction it slid in before the first of them.
    // Both 0 outside a slip episode (quiet: outside state B).
    Column<double> slipD;
    Column<int32_t> quiet;
    static constexpr uint8_t kSlipPoint = 1, kSlipEpisode = 2;
    // Stable link ids, separate from the memory order: a link keeps its id when the links are
    // re-sorted (Scene::reorderBodies) or others are removed (contact.Grid, compaction).
    // New links get nextId (the creation index while nothing was removed or reordered).
    // Events name links by id (idOf). Lazy column, as BodyStore::id_: empty while every id is
    // its row and nextId == size() (links never removed or re-sorted: no bytes); filled
    // (ensureIds) before the ids stop being the rows, emptied (dropIdentityIds) when they are
    // the rows again.
    std::vector<int64_t> id_;
    int64_t nextId = 0;
    int64_t idOf(std::size_t k) const { return id_.empty() ? int64_t(k) : id_[k]; }
    bool hasIds() const { return !id_.empty(); }
    // Every id, one per link (a copy).
    std::vector<int64_t> ids() const;
    // Stores the ids (0..size-1) if they are not stored yet.
    void ensureIds();
    // Empties the id column if every id is its row and nextId == size().
    void dropIdentityIds();
    // Order keys while links are parked (Scene::compactLinks): strictly increasing along the
    // store, so that a parked link returns to the place it had among the others (each body then
    // sums its links' forces in the order it would have without compaction). Not a column of
    // checkpoints: saving returns every parked link first, and the keys are dropped when no
    // link is parked. `ranked`: the keys exist (rank has one per link).
    std::vector<int64_t> rank;
    bool ranked = false;
    int64_t rankNext = 0;
    void ensureRank();
    void dropRank();
    // Appends the links rows[0..n) of src (every column, the material by value, the rank where
    // both are ranked); lazy columns present in one store only are first given to the other
    // (their implied values: the values read do not change).
    void appendFrom(InteractionStore& src, const std::vector<int64_t>& rows);

    std::size_t size() const { return i.size(); }
    const Material& mat(std::size_t k) const { return materials[material[k]]; }
    double theta0I(std::size_t k) const { return theta0.empty() ? 0.0 : theta0[2 * k]; }
    double theta0J(std::size_t k) const { return theta0.empty() ? 0.0 : theta0[2 * k + 1]; }
    double armI(std::size_t k) const { return armI_.empty() ? 0.5 * L0[k] : armI_[k]; }
    double armJ(std::size_t k) const { return armJ_.empty() ? 0.5 * L0[k] : armJ_[k]; }
    bool hasArms() const { return !armI_.empty(); }
    // Whether arms (ai, aj) of a link of length len are those an empty arm column means.
    static bool halfArms(double len, double ai, double aj);
    bool hasHistory() const { return !us0.empty(); }
    bool hasOutputs() const { return force.size() == 3 * size() && geom.size() == 3 * size(); }
    // Gives every link its force and geom entries (zeros for new ones) if it has none yet.
    void ensureOutputs();
    // Gives every link its friction history (zeros) if the store has none yet.
    void ensureHistory();
    void ensureTheta0();
    // Gives every link its arms (0.5 * L0, the values they have) if the store has none yet.
    void ensureArms();
    // Empties the arm columns if every link's arms are 0.5 * L0 (checkpoints of older versions).
    void dropHalfArms();
    // Sets arm_i (which = 0) or arm_j (which = 1) of links ids[0..n) to values[0..n) (n_values
    // = 1: the same for all; ids = nullptr: links 0..n-1); materializes the arm columns.
    // ParameterError on a non-finite value or a bad link id; nothing changes then.
    void setArms(int which, const int64_t* ids, std::size_t n, const double* values, std::size_t nValues);
    void checkSetArguments(const std::string& name, const int64_t* ids, std::size_t n, std::size_t nValues) const;
    // Calls f(name, column, values per link) for every per-link column (checkpoints save and
    // load them all through this one list; us0 ... slip_valid, theta0 and arm_i, arm_j may be
    // empty, see above; so may force and geom). The material table is saved by forEachMaterialColumn.
    template <class F>
    void forEachColumn(F&& f) {
        f("i", i, 1);
        f("j", j, 1);
        f("state", state, 1);
        f("kind", kind, 1);
        f("L0", L0, 1);
        f("arm_i", armI_, 1);
        f("arm_j", armJ_, 1);
        f("n0", n0, 2);
        f("theta0", theta0, 2);
        f("material", material, 1);
        f("force", force, 3);
        f("geom", geom, 3);
        f("us0", us0, 1);
        f("vt", vt, 1);
        f("slip_s", slipS, 1);
        f("slip_f", slipF, 1);
        f("slip_valid", slipValid, 1);
        f("slip_w", slipW, 1);
        f("slip_d", slipD, 1);
        f("quiet", quiet, 1);
        f("id", id_, 1);
    }
    // Permutes every link column: the link at order[r] moves to row r (a permutation of
    // 0..size-1); body ids i, j are not changed (Scene::reorderBodies remaps them).
    void permute(const std::vector<int64_t>& order);
    // Sets nextId past the largest id and checks they are unique and >= 0 (checkpoint load);
    // returns an empty string or what is wrong.
    std::string checkIds();
    // The column `name` of the material table as one value per material.
    std::vector<double> materialColumn(const char* name) const;
    // One value per link of the material parameter `name` (Kr, Ks, ..., Kt).
    std::vector<double> paramColumn(const std::string& name) const;
    // Sets parameter `name` of links ids[0..n) to values[0..n) (n_values = 1: the same value
    // for all; ids = nullptr: links 0..n-1). The links get the materials with those values
    // (found or added); unused materials are dropped. ParameterError naming the parameter on a
    // bad name, value or link id; nothing changes then.
    void setParam(const std::string& name, const int64_t* ids, std::size_t n, const double* values,
                  std::size_t nValues);
    void setParam(std::size_t k, double Material::*member, double value);
    // The index of a material with exactly these values (added if there is none).
    int32_t intern(const Material& m);
    // Replaces the material table (checkpoint load); links keep their indices.
    void setMaterials(std::vector<Material> m);
    // Drops materials no link uses (keeps the order of the others).
    void pruneMaterials();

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
    // Room for n links in every column (no reallocation while bonding a lattice).
    void reserve(std::size_t n);

    // Incremented on every change of the set of links (add, remove, compaction), so that
    // engines can rebuild what they derive from it (adjacency lists).
    uint64_t topologyVersion = 0;
    // Incremented by every anchor() (a new n0; bond() and contact() anchor too): with the
    // topology and the scene's epoch, it says that no link's n0 or L0 changed (the bond engines'
    // geometry table, engines/bond/GeometryTable.hpp, keys on it).
    uint64_t anchorVersion = 0;
    // Changes whenever an entry of `materials` is added or the table is replaced (intern,
    // setMaterials): caches of per-material values (fracture.Combined's reciprocals) key on it.
    uint64_t materialsVersion = 0;

  private:
    void pushLink(long a, long c, double len, double ai, double aj, int32_t m);
    // Bits of a material -> its index (built on demand, dropped after bulk changes).
    std::unordered_map<std::string, int32_t> index_;
    bool indexValid_ = false;
    int32_t last_ = -1;  // the material of the last intern() (lattices: all the same)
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
