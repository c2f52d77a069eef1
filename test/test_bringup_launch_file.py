"""launch/ddarm_idic.launch.py cannot run here (no `launch` package): check it is valid
Python that starts the right executables, with node names = executable names."""

import ast
import py_compile
from pathlib import Path

LAUNCH = Path(__file__).resolve().parents[1] / "launch" / "ddarm_idic.launch.py"


def node_calls(tree):
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "Node":
            yield {kw.arg: kw.value for kw in node.keywords}


def test_launch_file_compiles_and_names_the_executables(tmp_path):
    py_compile.compile(str(LAUNCH), cfile=str(tmp_path / "launch.pyc"), doraise=True)
    tree = ast.parse(LAUNCH.read_text())
    functions = [n.name for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert "generate_launch_description" in functions
    nodes = list(node_calls(tree))
    executables = {ast.literal_eval(kw["executable"]) for kw in nodes}
    assert executables == {"simulator", "idic_controller", "trajectory", "recorder"}
    for kw in nodes:
        assert ast.literal_eval(kw["name"]) == ast.literal_eval(kw["executable"])
        assert kw["package"].id == "PACKAGE"
        assert "parameters" in kw
    package = [n for n in tree.body if isinstance(n, ast.Assign) and n.targets[0].id == "PACKAGE"]
    assert ast.literal_eval(package[0].value) == "ddarm_idic"
    # the recorder is conditional on the `record` argument, the others are not
    conditional = {ast.literal_eval(kw["executable"]) for kw in nodes if "condition" in kw}
    assert conditional == {"recorder"}
    arguments = {
        ast.literal_eval(n.args[0])
        for n in ast.walk(tree)
        if isinstance(n, ast.Call) and getattr(n.func, "id", None) == "DeclareLaunchArgument"
    }
    assert arguments == {"params_file", "mode", "duration", "record"}
    # the installed config is what it loads by default
    assert "get_package_share_directory" in LAUNCH.read_text()
    assert "ddarm_idic.yaml" in LAUNCH.read_text()


def test_setup_installs_the_launch_file():
    setup = (LAUNCH.parents[1] / "setup.py").read_text()
    assert '"share/" + package_name + "/launch", glob("launch/*.py")' in setup
