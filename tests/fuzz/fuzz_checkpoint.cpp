// libFuzzer target for the checkpoint loader (doc/checkpoint.md, "Fuzzing"): every input is
// parsed as a checkpoint and, if it parses, restored into a scene that then takes two steps.
// Anything but a clean mesolith exception (a crash, an out-of-bounds read under ASan, an
// uncaught std:: exception, a hang) is a finding. Build and run:
//
//   tests/fuzz/run.sh [seconds]     # builds build-fuzz/ with clang -fsanitize=fuzzer,address,undefined
//
// Seed corpus: tests/fuzz/run.sh writes a few real checkpoints into build-fuzz/corpus first.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/Checkpoint.hpp"
#include "core/Scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
    using namespace mesolith;
    try {
        Checkpoint c = Checkpoint::fromBytes(std::string(reinterpret_cast<const char*>(data), size), "fuzz input");
        Scene s;
        s.restore(c);
        for (auto& e : s.engines)
            if (e->info().role == Role::Output) e->every = 1000000000;  // no files from the fuzzer
        for (auto& e : s.engines)  // legitimate parameters can ask for long runs: cap them
            if (e->info().find("max_iter")) e->set("max_iter", Value(100L));
        s.advance(2);
    } catch (const ParameterError&) {
    } catch (const StateError&) {  // CheckpointError included
    } catch (const InstabilityError&) {
    }
    return 0;
}
