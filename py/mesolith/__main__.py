"""Command line: python3 -m mesolith run SCRIPT [--out DIR] [script arguments...]
                 python3 -m mesolith doc-engines [FILE]
                 python3 -m mesolith engines"""
import argparse
import os
import runpy
import sys

from .output import ENV


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m mesolith", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="cmd", required=True)
    run = sub.add_parser("run", help="run a scene script")
    run.add_argument("script", help="the Python scene script")
    run.add_argument("--out", help="output folder of the script (default: the script's own choice)")
    doc = sub.add_parser("doc-engines", help="write the engine reference (Markdown) from the declarations")
    doc.add_argument("file", nargs="?", help="output file (default: standard output)")
    sub.add_parser("engines", help="list the registered engines")
    a, rest = parser.parse_known_args(argv)
    if rest and a.cmd != "run":
        parser.error("unrecognized arguments: %s" % " ".join(rest))

    if a.cmd == "run":
        if not os.path.isfile(a.script):
            parser.error("no such script: %s" % a.script)
        if a.out:
            os.makedirs(a.out, exist_ok=True)
            os.environ[ENV] = os.path.abspath(a.out)
        sys.argv = [a.script] + list(rest)  # the script's own arguments
        sys.path.insert(0, os.path.dirname(os.path.abspath(a.script)))
        runpy.run_path(a.script, run_name="__main__")
        return 0
    if a.cmd == "doc-engines":
        from .docgen import engine_reference
        text = engine_reference()
        if a.file:
            with open(a.file + ".tmp", "w") as f:
                f.write(text)
            os.replace(a.file + ".tmp", a.file)
        else:
            sys.stdout.write(text)
        return 0
    if a.cmd == "engines":
        from . import engine_names
        print("\n".join(engine_names()))
        return 0
    return 2


if __name__ == "__main__":
    sys.exit(main())
