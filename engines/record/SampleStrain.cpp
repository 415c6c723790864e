#include "SampleStrain.hpp"

#include "core/Checkpoint.hpp"
#include "core/Errors.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void SampleStrain::declare(Declaration<SampleStrain>& d) {
    d.summary("axial and lateral strain of a sample from its boundary groups")
        .role(Role::Output)
        .doc("Average strains of a sample from its boundary groups: axial strain (h - h0)/h0 with h the "
             "distance between the mean y of `top` and of `bottom`, lateral strain (w - w0)/w0 from the mean "
             "x of `right` and `left`; h0 and w0 are taken when the engine is prepared. Negative in "
             "compression. Publishes 'strain.axial' and 'strain.lateral' (the latter only when left and "
             "right are given).");
    d.param("top", &SampleStrain::top, IdList{}, "", "ids of the top boundary bodies");
    d.param("bottom", &SampleStrain::bottom, IdList{}, "", "ids of the bottom boundary bodies");
    d.param("left", &SampleStrain::left, IdList{}, "", "ids of the left boundary bodies (optional)");
    d.param("right", &SampleStrain::right, IdList{}, "", "ids of the right boundary bodies (optional)");
}

double SampleStrain::mean(const Scene& s, const IdList& ids, int c) {
    double m = 0.0;
    for (long id : ids) m += s.bodies.pos[2 * id + c];
    return m / double(ids.size());
}

void SampleStrain::prepare(Scene& s) {
    if (top.empty() || bottom.empty())
        throw ParameterError(std::string(kName) + ": top and bottom must be given (body ids)");
    if (left.empty() != right.empty())
        throw ParameterError(std::string(kName) + ": give both left and right, or neither");
    for (auto* g : {&top, &bottom, &left, &right})
        for (long id : *g) s.bodies.checkId(id, std::string(kName) + " boundary group");
    if (h0_ == 0.0) {
        h0_ = mean(s, top, 1) - mean(s, bottom, 1);
        if (!left.empty()) w0_ = mean(s, right, 0) - mean(s, left, 0);
    }
    if (h0_ == 0.0) throw ParameterError(std::string(kName) + ": top and bottom are at the same height");
    if (!left.empty() && w0_ == 0.0) throw ParameterError(std::string(kName) + ": left and right coincide");
}

void SampleStrain::action(Scene& s) {
    s.published["strain.axial"] = (mean(s, top, 1) - mean(s, bottom, 1)) / h0_ - 1.0;
    if (!left.empty()) s.published["strain.lateral"] = (mean(s, right, 0) - mean(s, left, 0)) / w0_ - 1.0;
}

MESOLITH_REGISTER_ENGINE(SampleStrain);

void SampleStrain::saveState(Scene&, CheckpointWriter& w, const std::string& pre) {
    w.real(pre + "h0", h0_);
    w.real(pre + "w0", w0_);
}

void SampleStrain::loadState(Scene&, const Checkpoint& c, const std::string& pre) {
    h0_ = c.real(pre + "h0");
    w0_ = c.real(pre + "w0");
}

}  // namespace mesolith
