// Bodies as columns: one contiguous array per attribute, so that engines are loops over
// arrays and Python sees each column as a NumPy view without a copy. Vectors (position,
// velocity, force) are stored interleaved, x0 y0 x1 y1 ..., i.e. as an (N, 2) C array.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/Column.hpp"

namespace mesolith {

// Degrees of freedom a body may have blocked. A blocked degree of freedom keeps its velocity
// (zero for a fixed body, or a prescribed value) whatever the forces; its position still
// advances with that velocity.
enum BodyFlag : uint32_t { BlockX = 1u, BlockY = 2u, BlockRotation = 4u, BlockAll = 7u };

class BodyStore {
  public:
    Column<double> pos, vel, force;               // 2 per body
    Column<double> theta, omega, torque;          // spin θ, ω = θ', moment M
    Column<double> mass, inertia, radius;
    Column<uint32_t> flags;                       // BodyFlag bits
    Column<uint32_t> group;                       // free bit mask for scripts
    // Stable body ids, separate from the memory order (the row): a body keeps its id when the
    // bodies are reordered (Scene::reorderBodies). add() gives the next id (nextId, the creation
    // index while nothing was reordered or loaded: id == row then). Events, catalogs and VTK
    // outputs name bodies by id (idOf); engines and groups hold rows (remapped on reorder).
    // Lazy column: id_ is empty while every id is its row and nextId == size() (a scene never
    // reordered: no bytes); it is filled (ensureIds) before the ids stop being the rows, and
    // emptied again (dropIdentityIds) when they are the rows again.
    std::vector<int64_t> id_;
    int64_t nextId = 0;
    int64_t idOf(std::size_t r) const { return id_.empty() ? int64_t(r) : id_[r]; }
    bool hasIds() const { return !id_.empty(); }
    // Every id, one per row (a copy; id_ itself where it is stored).
    std::vector<int64_t> ids() const;
    // Stores the ids (0..size-1) if they are not stored yet.
    void ensureIds();
    // Empties the id column if every id is its row and nextId == size().
    void dropIdentityIds();

    std::size_t size() const { return mass.size(); }
    // Adds one body; inertia < 0 selects the uniform disc I = m R^2 / 2 (= m r0^2 / 8 for a
    // lattice of spacing r0 = 2R). Throws ParameterError for a non-positive or NaN mass or
    // radius, or a non-finite position.
    std::size_t add(double x, double y, double mass, double radius, double inertia = -1.0, double theta = 0.0);
    void reserve(std::size_t n);
    void clear();
    // Throws ParameterError "<what>: body id N is out of range 0..size-1".
    void checkId(long id, const std::string& what) const;
    // Rows of the bodies with ids ids[0..n) (out[q] = row of ids[q]); ParameterError naming
    // `what` and the unknown id otherwise.
    std::vector<int64_t> rowsOf(const int64_t* ids, std::size_t n, const std::string& what = "rows") const;
    // Permutes every column: the body at row order[r] moves to row r (order must be a
    // permutation of 0..size-1, checked by the caller, Scene::reorderBodies).
    void permute(const std::vector<int64_t>& order);
    // Sets nextId past the largest id and checks that the ids are unique and >= 0 (after a
    // checkpoint load); returns an empty string or what is wrong.
    std::string checkIds();
    // Kinetic energy sum m v^2/2 + I w^2/2 over all bodies (fixed summation order).
    double kineticEnergy() const;
    // Calls f(name, column, values per body) for every column (checkpoints save and load them
    // all through this one list).
    template <class F>
    void forEachColumn(F&& f) {
        f("pos", pos, 2);
        f("vel", vel, 2);
        f("force", force, 2);
        f("theta", theta, 1);
        f("omega", omega, 1);
        f("torque", torque, 1);
        f("mass", mass, 1);
        f("inertia", inertia, 1);
        f("radius", radius, 1);
        f("flags", flags, 1);
        f("group", group, 1);
        f("id", id_, 1);
    }
};

}  // namespace mesolith
