"""The engine reference page (doc/engines.md), generated from the C++ declarations."""
from . import _mesolith


def _cell(text):
    """Text safe inside a Markdown table cell."""
    return text.replace("|", "\\|").replace("\n", " ")


def engine_reference():
    out = ["# Engine reference", "",
           "Generated from the engine declarations by `./dev doc` (`python3 -m mesolith doc-engines`);",
           "do not edit by hand. Each engine is a class in its role namespace (`bond.Linear` is",
           "`mesolith.bond.Linear`); its parameters are keyword arguments of the constructor and",
           "attributes, validated on assignment.", "",
           "Roles: the *integrator* moves the bodies and calls the *force* engines (in list order) at",
           "every force evaluation; *state* engines change link states after the velocity update (a",
           "change triggers a force re-evaluation); *output* and *generic* engines run where they stand",
           "in the list. Every engine also has `every` (interval in steps) and `label`.", ""]
    names = sorted(_mesolith.registered_engines())
    out.append("| engine | role | models |")
    out.append("|---|---|---|")
    for n in names:
        info = _mesolith.engine_info(n)
        out.append("| [`%s`](#%s) | %s | %s |" % (n, n.replace(".", "").lower(), info["role"], _cell(info["summary"])))
    out.append("")
    for n in names:
        info = _mesolith.engine_info(n)
        out += ["## %s" % n, "", "Role: %s. Python: `mesolith.%s`." % (info["role"], n), "",
                info["doc"].replace("\n", "  \n"), "",
                "| parameter | type | default | unit | allowed | meaning |", "|---|---|---|---|---|---|"]
        for p in info["params"]:
            out.append("| `%s` | %s | `%s` | %s | %s | %s |" % (
                p["name"], _cell(p["type"]), p["default_text"], p["unit"] or "-", _cell(p["range"]), _cell(p["doc"])))
        out.append("")
    return "\n".join(out)
