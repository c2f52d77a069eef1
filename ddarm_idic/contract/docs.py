"""`python -m ddarm_idic.contract.docs [--check]`: the parameter tables of docs/nodes.md and
docs/recording.md, generated from the specs (between ``<!-- parameters: NODE -->`` markers).

``--check`` writes nothing and exits 1 when a table is out of date
(test/system/test_parameter_docs_generated.py runs it).
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from .catalogue import MODEL_NODES, own_parameters, use_sim_time_spec
from .model import MODEL_PARAMETER_NAMES, MODEL_PARAMETERS
from .parameters import Spec

DOCS = Path(__file__).resolve().parents[2] / "docs"
#: the file each node's table is in
TABLES = {"simulator": "nodes.md", "trajectory": "nodes.md", "idic_controller": "nodes.md",
          "fake_arm_driver": "nodes.md", "recorder": "recording.md"}
BEGIN = ("<!-- parameters: {node} (generated from ddarm_idic/contract by "
         "python -m ddarm_idic.contract.docs) -->")
END = "<!-- end of parameters: {node} -->"
HEADER = ("| parameter | type | default | runtime | range, values | meaning |\n"
          "|---|---|---|---|---|---|")


def _cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def _default(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f"`{value}`" if value else '`""`'
    if isinstance(value, (list, tuple)):
        return f"`{json.dumps(list(value))}`"
    return repr(value)


def row(spec: Spec) -> str:
    values = []
    if spec.range is not None:
        low, high = (f"{v}" if isinstance(v, int) else f"{v:g}" for v in spec.range)
        values.append(f"[{low}, {high}]")
    if spec.constraints:
        values.append(spec.constraints)
    return "| " + " | ".join((
        f"`{spec.name}`", spec.type.replace("_", " "), _cell(_default(spec.default)),
        "read-only" if spec.read_only else "yes", _cell("; ".join(values)),
        _cell(spec.description))) + " |"


def table(node: str) -> str:
    """The generated block of ``node`` (without its markers): the table, for the default arm."""
    specs = [use_sim_time_spec(node)]
    lines = []
    if node == "simulator":
        specs += list(MODEL_PARAMETERS)
    elif node in MODEL_NODES:
        names = ", ".join(f"`{name}`" for name in MODEL_PARAMETER_NAMES)
        lines.append(f"The model parameters ({names}) as the simulator's, read-only; then:\n")
    specs += own_parameters(node)
    lines += [HEADER] + [row(spec) for spec in specs]
    if node in MODEL_NODES:
        lines.append("\nLengths, limits and frames are those of the package's arm "
                     "(`config/ddarm2.urdf`, joints `joint1`..`joint3`, task x, y); another arm "
                     "or task changes them.")
    return "\n".join(lines)


def render(text: str, nodes) -> str:
    """``text`` with the block of each of ``nodes`` regenerated (ValueError: markers missing)."""
    for node in nodes:
        begin, end = BEGIN.format(node=node), END.format(node=node)
        pattern = re.compile(re.escape(begin) + r"\n.*?\n" + re.escape(end), re.S)
        if not pattern.search(text):
            raise ValueError(f"no '{begin}' ... '{end}' block")
        text = pattern.sub(lambda _m: f"{begin}\n{table(node)}\n{end}", text, count=1)
    return text


def outdated(docs: Path = DOCS, write: bool = False) -> list:
    """The docs files whose tables differ from the specs (rewritten with ``write``)."""
    stale = []
    for name in sorted(set(TABLES.values())):
        path = docs / name
        old = path.read_text()
        new = render(old, [node for node, file in TABLES.items() if file == name])
        if new != old:
            stale.append(path)
            if write:
                path.write_text(new)
    return stale


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ddarm_idic.contract.docs",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="write nothing; exit 1 if stale")
    parser.add_argument("--docs", type=Path, default=DOCS, help=f"docs folder (default {DOCS})")
    args = parser.parse_args(argv)
    stale = outdated(args.docs, write=not args.check)
    for path in stale:
        print(f"{path}: {'out of date' if args.check else 'regenerated'}")
    return 1 if stale and args.check else 0


if __name__ == "__main__":
    sys.exit(main())
