"""The package's layers import one way (docs/layout.md): a module imports only modules of its own
layer or of layers below it, no two modules import each other (directly or round a cycle, imports
inside functions included), and the ROS-free layers import no ROS client library or message
package. Read from the source with ``ast``, so a lazy import cannot hide an edge."""

import ast
from pathlib import Path

from conftest import REPO

PACKAGE = REPO / "ddarm_idic"

#: layer of each subpackage: a module may import from a layer with a number <= its own; two
#: subpackages of the same number (ros, bag) may not import each other
LAYERS = {"core": 0, "runtime": 1, "contract": 2, "ros": 3, "bag": 3, "analysis": 4, "nodes": 5, "cli": 6}
#: layers that must run without a ROS install (no rclpy, no *_msgs, no lifecycle_msgs)
ROS_FREE = {"core", "runtime", "contract", "bag", "analysis"}
ROS_ROOTS = ("rclpy", "rosidl_runtime_py", "rcl_interfaces", "lifecycle_msgs", "builtin_interfaces")


def module_name(path: Path) -> str:
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imported(name: str, path: Path, known: dict[str, Path]) -> set[str]:
    """Every module ``name`` imports (absolute, resolved from relative; sub-modules of a
    ``from package import module`` form included)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - (node.level - 1)]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module
            out.add(module)
            out.update(f"{module}.{a.name}" for a in node.names if f"{module}.{a.name}" in known)
    return out


def layer_of(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 and parts[0] == "ddarm_idic" else None


def graph() -> dict[str, set[str]]:
    known = modules()
    return {
        name: {m for m in imported(name, path, known) if m in known and m != name}
        for name, path in known.items()
    }


def test_every_subpackage_has_a_layer():
    folders = {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    assert folders, "no subpackages found"
    assert folders <= set(LAYERS), sorted(folders - set(LAYERS))


def test_no_module_imports_a_layer_above_or_beside_it():
    offenders = []
    edges = graph()
    assert sum(len(v) for v in edges.values()) > 50  # the walk sees the package's imports
    for name, targets in edges.items():
        mine = layer_of(name)
        for target in targets:
            theirs = layer_of(target)
            if mine is None or theirs is None or mine == theirs:
                continue
            if LAYERS[theirs] >= LAYERS[mine]:
                offenders.append(f"{name} -> {target}")
    assert not offenders, offenders


def test_no_import_cycle():
    edges = graph()
    cycles = []
    state: dict[str, int] = {}  # 1 on the stack, 2 done

    def visit(node, stack):
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges[node]):
            if state.get(nxt) == 1:
                cycles.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt, stack)
        stack.pop()
        state[node] = 2

    for node in sorted(edges):
        if node not in state:
            visit(node, [])
    assert not cycles, cycles


def test_ros_free_layers_import_no_ros():
    known = modules()
    offenders = []
    for name, path in known.items():
        if layer_of(name) not in ROS_FREE:
            continue
        for target in imported(name, path, known):
            root = target.split(".")[0]
            if root in ROS_ROOTS or root.endswith("_msgs") or root.endswith("_srvs"):
                offenders.append(f"{name} -> {target}")
    assert not offenders, offenders
