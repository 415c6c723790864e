"""Where scripts write their outputs: `python3 -m mesolith run SCRIPT --out DIR` sets it."""
import os

ENV = "MESOLITH_OUT"


def output_dir(default):
    """The output folder of the running script (created): --out of the CLI, else `default`."""
    d = os.environ.get(ENV) or default
    os.makedirs(d, exist_ok=True)
    return d
