#include "VelocityLoad.hpp"

#include "core/Errors.hpp"
#include "core/Scene.hpp"

namespace mesolith {

void VelocityLoad::declare(Declaration<VelocityLoad>& d) {
    d.summary("prescribed velocity or fixed bodies (blocked degrees of freedom)")
        .role(Role::Generic)
        .doc("Prescribed velocity on a group of bodies: the chosen degrees of freedom (`dofs`, any of "
             "'x', 'y', 't' for the spin) are blocked and keep the given velocity, whatever the forces; "
             "velocity (0, 0) with dofs 'xyt' fixes the bodies. The integrator books the work the "
             "supports do as work['supports']. Publishes '<label>.fx' and '<label>.fy', the reaction "
             "force the boundary exerts on the sample (minus the sum of the engine forces on the "
             "bodies, at the end of the step).");
    d.param("bodies", &VelocityLoad::bodies, IdList{}, "", "ids of the bodies");
    d.param("velocity", &VelocityLoad::velocity, Vec2{0.0, 0.0}, "length/time", "prescribed velocity (vx, vy)")
        .range(-1e300, 1e300);
    d.param("omega", &VelocityLoad::omega, 0.0, "rad/time", "prescribed angular velocity (with 't' in dofs)")
        .range(-1e300, 1e300);
    d.param("dofs", &VelocityLoad::dofs, std::string("xy"), "",
            "blocked degrees of freedom: a combination of 'x', 'y' and 't' (rotation)");
}

void VelocityLoad::prepare(Scene& s) {
    if (bodies.empty())
        throw ParameterError(std::string(kName) + ".bodies is empty: give the ids of the bodies");
    for (long id : bodies) s.bodies.checkId(id, std::string(kName) + ".bodies");
    mask_ = 0;
    for (char c : dofs) {
        if (c == 'x') mask_ |= BlockX;
        else if (c == 'y') mask_ |= BlockY;
        else if (c == 't') mask_ |= BlockRotation;
        else
            throw ParameterError(std::string(kName) + ".dofs = \"" + dofs +
                                 "\" is out of range: allowed a combination of 'x', 'y', 't'");
    }
    if (!mask_) throw ParameterError(std::string(kName) + ".dofs is empty: allowed a combination of 'x', 'y', 't'");
    apply(s);
}

void VelocityLoad::apply(Scene& s) const {
    auto& b = s.bodies;
    for (long id : bodies) {
        b.flags[id] |= mask_;
        if (mask_ & BlockX) b.vel[2 * id] = velocity[0];
        if (mask_ & BlockY) b.vel[2 * id + 1] = velocity[1];
        if (mask_ & BlockRotation) b.omega[id] = omega;
    }
}

void VelocityLoad::action(Scene& s) {
    apply(s);
    double fx = 0.0, fy = 0.0;
    for (long id : bodies) {
        fx -= s.bodies.force[2 * id];
        fy -= s.bodies.force[2 * id + 1];
    }
    // The published names, made once per label (not a string per step) and looked up once per
    // epoch (Scene::slot).
    const std::string& label = Scene::labelRef(*this);
    if (label != name_) {
        name_ = label;
        nameFx_ = name_ + ".fx";
        nameFy_ = name_ + ".fy";
        pubFx_ = pubFy_ = Scene::SlotCache{};
    }
    s.slot(s.published, nameFx_.c_str(), pubFx_) = fx;
    s.slot(s.published, nameFy_.c_str(), pubFy_) = fy;
}

MESOLITH_REGISTER_ENGINE(VelocityLoad);

}  // namespace mesolith
