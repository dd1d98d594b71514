"""The run-folder schema (common/runfolder/schema.hpp) as the C++ side declares it.

runfolder_schema.json beside this file is `build/bin/teleop_runfolder_schema` output, committed so that the
page needs no build; a unit test (tests/unit/runfolder) fails when it differs from the C++ declaration.
Regenerate with `build/bin/teleop_runfolder_schema > deploy/results_page/teleop_results/runfolder_schema.json`.

    PLANT = Layout("plant")
    PLANT.t_ns            -> "t_ns" (AttributeError if the plant's layout has no such column)
    PLANT.joint(PLANT.q, 2) -> "q2"
    PLANT.tip_xyz         -> ("tip_x", "tip_y", "tip_z")
"""
import json
from pathlib import Path

SCHEMA_FILE = Path(__file__).with_name("runfolder_schema.json")
SCHEMA = json.loads(SCHEMA_FILE.read_text())


class Layout:
    """The CSV columns of one service kind, by attribute: a declared name or per-joint prefix is
    returned as itself, anything else raises AttributeError naming the kind."""

    def __init__(self, kind, schema=SCHEMA):
        if kind not in schema["csv"]:
            raise KeyError(f"run-folder schema: no CSV layout for service kind '{kind}'")
        self.kind = kind
        self._specs = {c["name"]: c for c in schema["csv"][kind]}

    def __getattr__(self, name):
        if name.startswith("_"):
            raise AttributeError(name)
        if name.endswith("_xyz"):  # ref_xyz, tip_xyz: the three position columns
            return tuple(getattr(self, f"{name[:-3]}{axis}") for axis in "xyz")
        if name in self._specs:
            return name
        raise AttributeError(f"run-folder schema: the {self.kind} CSV has no column '{name}'")

    def joint(self, prefix, i):
        """The column of joint `i` of the per-joint group `prefix`: joint("q", 2) = "q2"."""
        spec = self._specs.get(prefix)
        if not spec or spec["repeat"] != "per_joint":
            raise AttributeError(f"run-folder schema: the {self.kind} CSV has no per-joint column '{prefix}'")
        return f"{prefix}{i}"

    def spec(self, column):
        """The declaration of a concrete column (q2 -> the declaration of q), or None."""
        if column in self._specs:
            return self._specs[column]
        prefix = column.rstrip("0123456789")
        spec = self._specs.get(prefix)
        return spec if spec and spec["repeat"] == "per_joint" and prefix != column else None

    def is_integer(self, column):
        spec = self.spec(column)
        return bool(spec) and spec["type"] == "integer"

    def unit(self, column):
        spec = self.spec(column)
        return spec["unit"] if spec else None
