#include "Engine.hpp"

#include <sstream>

namespace mesolith {

Value Engine::get(const std::string& name) const {
    const ParamInfo* p = info().find(name);
    if (!p) throw ParameterError(info().name + " has no parameter '" + name + "'");
    return p->get(*this);
}

void Engine::set(const std::string& name, const Value& v) {
    const ParamInfo* p = info().find(name);
    if (!p) {
        std::ostringstream os;
        os << info().name << " has no parameter '" << name << "'; its parameters are:";
        for (auto& q : info().params) os << ' ' << q.name;
        throw ParameterError(os.str());
    }
    p->validate(info().name, v);
    p->set(*this, v);
    needsPrepare = true;
}

void Engine::remap(Scene&, const std::vector<int64_t>& bodyRow, const std::vector<int64_t>&) {
    if (bodyRow.empty()) return;
    for (auto& p : info().params) {
        if (p.type != ParamType::Ids) continue;
        IdList ids = std::get<IdList>(p.get(*this));
        bool changed = false;
        for (long& r : ids)
            if (r >= 0 && std::size_t(r) < bodyRow.size() && bodyRow[std::size_t(r)] != r) {
                r = long(bodyRow[std::size_t(r)]);
                changed = true;
            }
        // Set without needsPrepare: the engine acts on the same bodies, its prepared state
        // (reference lengths, masks, work sums per group entry) stays valid.
        if (changed) p.set(*this, ids);
    }
}

EngineRegistry& EngineRegistry::instance() {
    static EngineRegistry r;
    return r;
}

void EngineRegistry::add(const EngineInfo& info, Factory f) { entries_[info.name] = {&info, std::move(f)}; }

std::shared_ptr<Engine> EngineRegistry::create(const std::string& name) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) {
        std::ostringstream os;
        os << "unknown engine '" << name << "'; known engines:";
        for (auto& [n, _] : entries_) os << ' ' << n;
        throw ParameterError(os.str());
    }
    return it->second.second();
}

const EngineInfo& EngineRegistry::info(const std::string& name) const {
    auto it = entries_.find(name);
    if (it == entries_.end()) throw ParameterError("unknown engine '" + name + "'");
    return *it->second.first;
}

std::vector<std::string> EngineRegistry::names() const {
    std::vector<std::string> out;
    for (auto& [n, _] : entries_) out.push_back(n);
    return out;
}

}  // namespace mesolith
