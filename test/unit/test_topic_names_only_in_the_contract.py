"""Every topic and service name is written once, in ddarm_idic/contract/topics.py: no other module
of the package or the benchmarks has one as a string literal (docstrings and comments aside), so a
renamed topic cannot leave a node, bringup or the bag reader on the old name. Read with ``ast``."""

import ast

from conftest import REPO

from ddarm_idic.contract import topics as T

#: the absolute names (``robot_description`` is also a value of the controller's model_source)
NAMES = {t.name for t in T.TOPICS if t.name.startswith("/")} | {
    T.TRAJECTORY_START.name, T.SIMULATOR_SET_PARAMETERS.name}
CONTRACT = REPO / "ddarm_idic" / "contract" / "topics.py"


def literals(path):
    """(line, text) of the string constants of ``path`` that are not docstrings."""
    tree = ast.parse(path.read_text())
    docstrings = {id(node.body[0].value) for node in ast.walk(tree)
                  if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef,
                                       ast.AsyncFunctionDef))
                  and node.body and isinstance(node.body[0], ast.Expr)
                  and isinstance(node.body[0].value, ast.Constant)}
    for node in ast.walk(tree):
        if (isinstance(node, ast.Constant) and isinstance(node.value, str)
                and id(node) not in docstrings):
            yield node.lineno, node.value


def offenders(paths):
    return [f"{p.relative_to(REPO)}:{line}: {text!r}" for p in paths for line, text in literals(p)
            if text in NAMES]


def test_no_topic_name_outside_the_contract():
    paths = [p for p in sorted((REPO / "ddarm_idic").rglob("*.py")) if p != CONTRACT]
    paths += sorted((REPO / "bench").glob("*.py"))
    assert len(paths) > 50
    assert not offenders(paths), offenders(paths)


def test_a_literal_name_is_found(tmp_path):
    planted = tmp_path / "planted.py"
    planted.write_text('"""/joint_states in a docstring is fine."""\nTOPIC = "/joint_states"\n')
    found = [(line, text) for line, text in literals(planted) if text in NAMES]
    assert found == [(2, "/joint_states")]
    assert offenders([CONTRACT])  # the contract itself has them all
